// MainWindow's widgets and menus (Yumer et al. 2015, Figure 2): built once, connected to the controller.
#include <QComboBox>
#include <QDateTime>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QInputDialog>
#include <QLabel>
#include <QMenuBar>
#include <QProgressBar>
#include <QPushButton>
#include <QSplitter>
#include <QStatusBar>
#include <QToolBar>
#include <QVBoxLayout>

#include "main_window_ids.hpp"
#include "procspace/explorer/main_window.hpp"
#include "procspace/explorer/map_pane.hpp"
#include "procspace/explorer/mesh_exporter.hpp"
#include "procspace/explorer/sliders_pane.hpp"
#include "procspace/explorer/widgets.hpp"

namespace procspace::explorer {
using namespace main_window_ids;

void MainWindow::buildUi() {
  tabs_ = new QTabWidget;
  setCentralWidget(tabs_);

  // Latent navigation: arrows around the central view (left: -X -Y -Z, right: +X +Y +Z).
  auto* nav = new QWidget;
  auto* navLayout = new QHBoxLayout(nav);
  auto* left = new QVBoxLayout;
  auto* right = new QVBoxLayout;
  view_ = new MeshView;
  view_->setMessage("Open a bundle (File > Open bundle...)");
  for (size_t i = 0; i < std::size(kMoves); ++i) {
    auto* tile = new ArrowTile(kMoves[i], QString("%1 or %2").arg(kShortcuts[i][0], kShortcuts[i][1]));
    arrows_.push_back(tile);
    (kMoves[i].direction < 0 ? left : right)->addWidget(tile);
    connect(tile, &ArrowTile::pressed, this,
            [this](train::Move m) { guarded([&] { controller_->move(m); }); });
  }
  left->addStretch();
  right->addStretch();
  navLayout->addLayout(left);
  navLayout->addWidget(view_, 1);
  navLayout->addLayout(right);
  connect(view_, &MeshView::meshShown, this, &MainWindow::onMeshShown);

  // Right column: positioning frame (top), gallery and interpolation (bottom), as in Figure 2.
  positioning_ = new PositioningPane;
  auto* positioningBox = new QGroupBox("Parametric positioning");
  (new QVBoxLayout(positioningBox))->addWidget(positioning_);

  gallery_ = new QListWidget;
  gallery_->setViewMode(QListView::IconMode);
  gallery_->setIconSize(QSize(ArrowTile::kThumbSize, ArrowTile::kThumbSize));
  gallery_->setResizeMode(QListView::Adjust);
  gallery_->setMovement(QListView::Static);
  gallery_->setGridSize(QSize(ArrowTile::kThumbSize + 16, ArrowTile::kThumbSize + 24));
  gallery_->setWordWrap(true);
  gallery_->setMinimumHeight(140);
  auto* saveButton = new QPushButton("Save");
  auto* renameButton = new QPushButton("Rename");
  auto* removeButton = new QPushButton("Remove");
  auto* jumpButton = new QPushButton("Jump to");
  auto selected = [this] { return gallery_->currentRow(); };
  connect(saveButton, &QPushButton::clicked, this, [this] {
    if (!controller_) return;
    bool ok = false;
    const QString name =
        QInputDialog::getText(this, "Save model", "Name:", QLineEdit::Normal,
                              QString("model %1").arg(controller_->state().saved.size() + 1), &ok);
    if (ok)
      guarded([&] {
        controller_->saveCurrent(name);
        addLandmark(space_->decode(controller_->state().current));
      });
  });
  connect(renameButton, &QPushButton::clicked, this, [this, selected] {
    const int row = selected();
    if (!controller_ || row < 0) return;
    bool ok = false;
    const QString name =
        QInputDialog::getText(this, "Rename model", "Name:", QLineEdit::Normal,
                              QString::fromStdString(controller_->state().saved[size_t(row)].name), &ok);
    if (ok) guarded([&] { controller_->renameSaved(row, name); });
  });
  connect(removeButton, &QPushButton::clicked, this, [this, selected] {
    if (controller_ && selected() >= 0) guarded([&] { controller_->removeSaved(selected()); });
  });
  connect(jumpButton, &QPushButton::clicked, this, [this, selected] {
    if (controller_ && selected() >= 0) guarded([&] { controller_->jumpToSaved(selected()); });
  });
  connect(gallery_, &QListWidget::itemDoubleClicked, this, [this](QListWidgetItem* item) {
    if (controller_) guarded([&] { controller_->jumpToSaved(gallery_->row(item)); });
  });
  presets_ = new QComboBox;
  presets_->setObjectName("presets");
  presets_->setToolTip("The model's presets: choosing one jumps to its encoded latent point");
  connect(presets_, &QComboBox::activated, this, [this](int i) {
    if (controller_ && i > 0) guarded([&] { controller_->jumpToPreset(i - 1); });
  });
  auto* galleryBox = new QGroupBox("Saved models");
  auto* galleryLayout = new QVBoxLayout(galleryBox);
  presetsRow_ = new QWidget;
  auto* presetsLayout = new QHBoxLayout(presetsRow_);
  presetsLayout->setContentsMargins(0, 0, 0, 0);
  presetsLayout->addWidget(new QLabel("Presets"));
  presetsLayout->addWidget(presets_, 1);
  galleryLayout->addWidget(presetsRow_);
  galleryLayout->addWidget(gallery_);
  auto* galleryButtons = new QHBoxLayout;
  for (QPushButton* b : {saveButton, renameButton, removeButton, jumpButton}) galleryButtons->addWidget(b);
  galleryLayout->addLayout(galleryButtons);

  interpolation_ = new InterpolationPane;
  coordinates_ = new QComboBox;
  coordinates_->addItem("Mean value coordinates");
  coordinates_->addItem("Wachspress coordinates");
  connect(coordinates_, &QComboBox::currentIndexChanged, this, [this](int i) {
    interpolation_->setKind(i == 0 ? BarycentricKind::kMeanValue : BarycentricKind::kWachspress);
  });
  connect(interpolation_, &InterpolationPane::dragStarted, this, [this] {
    if (controller_) dragKey_ = controller_->beginGesture();
  });
  connect(interpolation_, &InterpolationPane::weightsChanged, this, [this](const std::vector<double>& w) {
    if (controller_ && w.size() == controller_->state().saved.size())
      guarded([&] { controller_->blendSaved(w, dragKey_); });
  });
  auto* interpolationBox = new QGroupBox("Shape interpolation");
  auto* interpolationLayout = new QVBoxLayout(interpolationBox);
  interpolationLayout->addWidget(interpolation_, 1);
  interpolationLayout->addWidget(coordinates_);

  auto* side = new QSplitter(Qt::Vertical);
  side->addWidget(positioningBox);
  side->addWidget(interpolationBox);
  side->addWidget(galleryBox);
  side->setStretchFactor(0, 2);
  side->setStretchFactor(1, 3);
  side->setStretchFactor(2, 2);
  auto* latent = new QSplitter(Qt::Horizontal);
  latent->addWidget(nav);
  latent->addWidget(side);
  latent->setStretchFactor(0, 3);
  latent->setStretchFactor(1, 1);
  tabs_->addTab(latent, "Latent navigation");

  sliders_ = new SlidersPane;
  tabs_->addTab(sliders_, "Sliders");
  connect(sliders_, &SlidersPane::gestureStarted, this, [this] {
    if (controller_) sliderKey_ = controller_->beginGesture();
  });
  connect(sliders_, &SlidersPane::valuesChanged, this, [this](const std::vector<double>& unit) {
    if (controller_) guarded([&] { controller_->setSliders(unit, sliderKey_); });
  });
  connect(sliders_, &SlidersPane::backToLatentRequested, this,
          [this] { tabs_->setCurrentIndex(kLatentTab); });
  connect(sliders_->view(), &MeshView::meshShown, this, &MainWindow::onMeshShown);

  // The design map (sampling/kde, Talton et al. 2009): the KDE baseline's interface.
  map_ = new MapPane;
  tabs_->addTab(map_, "Design map");
  tabs_->setTabToolTip(kMapTab, "The landmarks' design map (Talton et al. 2009)");
  connect(map_->view(), &MeshView::meshShown, this, &MainWindow::onMeshShown);
  connect(map_, &MapPane::hovered, this, [this](const std::vector<double>& unit) {
    mapHover_ = unit;
    requestMainView();
  });
  connect(map_, &MapPane::hoverEnded, this, [this] {
    mapHover_.clear();
    requestMainView();
  });
  connect(map_, &MapPane::clicked, this, [this](const std::vector<double>& unit) {
    if (controller_) guarded([&] { controller_->selectOnMap(unit); });
  });
  connect(map_, &MapPane::iconsChanged, this, [this] {
    if (tabs_->currentIndex() == kMapTab) requestThumbnails();
  });
  connect(map_, &MapPane::constraintsChanged, this, [this](const QString& text) {
    if (controller_) controller_->logAction("map", "constraints " + text);
  });
  connect(map_, &MapPane::saveRequested, this, [this] { guarded([&] { addLandmark(currentParams()); }); });
  connect(map_, &MapPane::layoutChanged, this, [this](const QString& text) {
    if (controller_) controller_->logAction("map", "layout " + text);
  });
  connect(tabs_, &QTabWidget::currentChanged, this, &MainWindow::onTabChanged);

  step_ = new QDoubleSpinBox;
  step_->setRange(0.01, 1.0);
  step_->setSingleStep(0.01);
  step_->setDecimals(2);
  step_->setValue(train::LatentNavigator::kDefaultStep);
  step_->setToolTip("Arrow step, as a fraction of each latent axis' extent");
  connect(step_, &QDoubleSpinBox::valueChanged, this, [this](double v) {
    if (controller_) guarded([&] { controller_->setStep(v); });
  });
  navigationToolbar_ = addToolBar("Navigation");
  navigationToolbar_->setObjectName("navigation");
  navigationToolbar_->addWidget(new QLabel(" Step size "));
  navigationToolbar_->addWidget(step_);

  exporter_ = new MeshExporter(this);
  exportProgress_ = new QProgressBar;
  exportProgress_->setRange(0, 0);  // busy: generation and writing report no fraction
  exportProgress_->setMaximumWidth(160);
  exportProgress_->setToolTip("Exporting the mesh");
  exportProgress_->hide();
  statusBar()->addPermanentWidget(exportProgress_);
  connect(exporter_, &MeshExporter::finished, this, [this](const QString& path, qint64 triangles) {
    exportProgress_->hide();
    statusBar()->showMessage(QString("Exported %1 (%2 triangles)").arg(path).arg(triangles), 8000);
    if (controller_) controller_->logAction("file", "export mesh " + path);
    emit exportFinished(path, QString());
  });
  connect(exporter_, &MeshExporter::failed, this, [this](const QString& path, const QString& message) {
    exportProgress_->hide();
    statusBar()->clearMessage();
    showError("Export failed", QString("Cannot export the mesh to %1:\n%2").arg(path, message));
    emit exportFinished(path, message);
  });
  tileTimer_.setSingleShot(true);
  tileTimer_.setInterval(40);
  connect(&tileTimer_, &QTimer::timeout, this, &MainWindow::applyTileImages);
  // A slow model (an external generator) shows that the main view is being made instead of looking frozen.
  slowMainTimer_.setSingleShot(true);
  slowMainTimer_.setInterval(kSlowMainMs);
  connect(&slowMainTimer_, &QTimer::timeout, this, [this] {
    if (!mainShowsCurrent_) currentView()->setMessage("Generating the model...");
  });
  latentLabel_ = new QLabel("no bundle");
  thumbProgress_ = new QLabel;
  timingLabel_ = new QLabel;
  statusBar()->addWidget(latentLabel_, 1);
  statusBar()->addPermanentWidget(thumbProgress_);
  statusBar()->addPermanentWidget(timingLabel_);
}

void MainWindow::buildMenus() {
  QMenu* file = menuBar()->addMenu("&File");
  studyHidden_ << file->addAction("Open &bundle...", QKeySequence::Open, this, [this] {
    const QString dir = QFileDialog::getExistingDirectory(this, "Open bundle");
    if (!dir.isEmpty()) openBundle(dir);
  });
  studyHidden_ << file->addAction("Open &session...", this, [this] {
    const QString path = QFileDialog::getOpenFileName(this, "Open session", {}, "Sessions (*.json)");
    if (!path.isEmpty()) openSession(path);
  });
  studyHidden_ << file->addAction("&Save session", QKeySequence::Save, this, [this] { saveSession(); });
  studyHidden_ << file->addAction("Save session &as...", QKeySequence::SaveAs, this, [this] {
    lastSavedSessionPath_.clear();
    saveSession();
  });
  recentMenu_ = file->addMenu("&Recent files");
  studyHidden_ << recentMenu_->menuAction();
  studyHidden_ << file->addSeparator();
  studyHidden_ << file->addAction("&Export mesh...", QKeySequence("Ctrl+E"), this, [this] { exportMesh(); });
  studyHidden_ << file->addAction("Export &params JSON...", this, [this] { exportParams(); });
  file->addSeparator();
  file->addAction("&Quit", QKeySequence::Quit, this, &QWidget::close);
  updateRecentMenu();

  QMenu* edit = menuBar()->addMenu("&Edit");
  undoAction_ = edit->addAction("&Undo", QKeySequence::Undo, this, [this] {
    if (controller_) controller_->undoStack()->undo();
  });
  redoAction_ = edit->addAction("&Redo", QKeySequence::Redo, this, [this] {
    if (controller_) controller_->undoStack()->redo();
  });
  undoAction_->setEnabled(false);
  redoAction_->setEnabled(false);
  edit->addSeparator();
  studyHidden_ << edit->addAction("&Randomize", QKeySequence("Ctrl+R"), this, [this] {
    if (controller_) guarded([&] { controller_->randomize(uint64_t(QDateTime::currentMSecsSinceEpoch())); });
  });
  edit->addAction("Sa&ve current model", QKeySequence("Ctrl+D"), this, [this] {
    if (!controller_) return;
    guarded([&] {
      // Saving in any interface adds a landmark (the collaborative loop); the gallery keeps latent points.
      addLandmark(currentParams());
      if (currentInterface() == study::Interface::kNavigation)
        controller_->saveCurrent(QString("model %1").arg(controller_->state().saved.size() + 1));
    });
  });

  QMenu* navigate = menuBar()->addMenu("&Navigate");
  for (size_t i = 0; i < std::size(kMoves); ++i) {
    QAction* a = navigate->addAction(QString("Move %1").arg(moveName(kMoves[i])));
    a->setShortcuts({QKeySequence(kShortcuts[i][0]), QKeySequence(kShortcuts[i][1])});
    const train::Move m = kMoves[i];
    connect(a, &QAction::triggered, this, [this, m] {
      if (controller_ && tabs_->currentIndex() == kLatentTab) guarded([&] { controller_->move(m); });
    });
  }
  navigate->addSeparator();
  navigate->addAction("Reset &view", QKeySequence("Home"), this, [this] {
    (tabs_->currentIndex() == kSlidersTab ? sliders_->view() : view_)->resetView();
  });
}

}  // namespace procspace::explorer
