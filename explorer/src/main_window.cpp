#include "procspace/explorer/main_window.hpp"

#include <QApplication>
#include <QComboBox>
#include <QDateTime>
#include <QDir>
#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QEventLoop>
#include <QFileDialog>
#include <QFileInfo>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QInputDialog>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QProgressBar>
#include <QPushButton>
#include <QSet>
#include <QSettings>
#include <QSignalBlocker>
#include <QSplitter>
#include <QStandardPaths>
#include <QStatusBar>
#include <QTabBar>
#include <QTimer>
#include <QToolBar>
#include <QVBoxLayout>
#include <algorithm>
#include <cstdio>

#include "procspace/explorer/app.hpp"
#include "procspace/explorer/map_pane.hpp"
#include "procspace/explorer/mesh_exporter.hpp"
#include "procspace/explorer/sliders_pane.hpp"
#include "procspace/explorer/widgets.hpp"
#include "procspace/models/params_io.hpp"

namespace procspace::explorer {
namespace {

constexpr int kMainId = 1;
constexpr int kSliderId = 2;
constexpr int kArrowIdBase = 100;  // + 2 * tile + (0 next, 1 last)
constexpr int kSavedIdBase = 1000;
constexpr int kMapId = 3;
constexpr int kMapIconIdBase = 100000;
constexpr int kThumbCacheSize = 400;
constexpr int kMaxRecent = 8;
enum Tab { kLatentTab = 0, kSlidersTab = 1, kMapTab = 2 };

const Move kMoves[] = {{0, -1}, {1, -1}, {2, -1}, {0, 1}, {1, 1}, {2, 1}};
// Two shortcuts per move: arrow/page keys and a letter pair per axis.
const char* const kShortcuts[][2] = {{"Left", "A"},  {"Down", "S"}, {"PgDown", "Q"},
                                     {"Right", "D"}, {"Up", "W"},   {"PgUp", "E"}};

QString pointText(const Eigen::VectorXf& z) {
  QStringList parts;
  for (Eigen::Index i = 0; i < z.size(); ++i) parts << QString::number(z[i], 'f', 3);
  return "(" + parts.join(", ") + ")";
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5))];
}

}  // namespace

MainWindow::MainWindow(WindowOptions options, QWidget* parent)
    : QMainWindow(parent), options_(std::move(options)) {
  if (!options_.logPath.isEmpty()) {
    try {
      QDir().mkpath(QFileInfo(options_.logPath).absolutePath());
      log_ =
          std::make_unique<InteractionLog>(options_.logPath.toStdString(), InteractionLog::new_session_id());
    } catch (const std::exception& e) {
      printError(QString("interaction log disabled: %1").arg(QString::fromStdString(e.what())));
    }
  }
  buildUi();
  buildMenus();
  setWindowTitle("ProcSpace explorer");
}

MainWindow::~MainWindow() {
  // Stop the workers before the widgets their queued results would reach.
  mainThread_.reset();
  thumbThreads_.clear();
}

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
    connect(tile, &ArrowTile::pressed, this, [this](Move m) { guarded([&] { controller_->move(m); }); });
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
  step_->setValue(LatentNavigator::kDefaultStep);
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
  latentLabel_ = new QLabel("no bundle");
  timingLabel_ = new QLabel;
  statusBar()->addWidget(latentLabel_, 1);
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
      if (currentInterface() == Interface::Navigation)
        controller_->saveCurrent(QString("model %1").arg(controller_->state().saved.size() + 1));
    });
  });

  QMenu* navigate = menuBar()->addMenu("&Navigate");
  for (size_t i = 0; i < std::size(kMoves); ++i) {
    QAction* a = navigate->addAction(QString("Move %1").arg(moveName(kMoves[i])));
    a->setShortcuts({QKeySequence(kShortcuts[i][0]), QKeySequence(kShortcuts[i][1])});
    const Move m = kMoves[i];
    connect(a, &QAction::triggered, this, [this, m] {
      if (controller_ && tabs_->currentIndex() == kLatentTab) guarded([&] { controller_->move(m); });
    });
  }
  navigate->addSeparator();
  navigate->addAction("Reset &view", QKeySequence("Home"), this, [this] {
    (tabs_->currentIndex() == kSlidersTab ? sliders_->view() : view_)->resetView();
  });
}

void MainWindow::guarded(const std::function<void()>& action) {
  try {
    action();
  } catch (const std::exception& e) {
    showError("ProcSpace explorer", QString::fromStdString(e.what()));
  }
}

void MainWindow::showError(const QString& title, const QString& message) {
  printError(message);
  auto* box = new QMessageBox(QMessageBox::Warning, title, message, QMessageBox::Ok, this);
  box->setAttribute(Qt::WA_DeleteOnClose);
  box->open();  // window-modal, does not block the event loop
}

void MainWindow::setSpace(std::shared_ptr<const ModelSpace> space) {
  space_ = space;
  if (!mainThread_) {
    mainThread_ = std::make_unique<RenderThread>(space, "explorer-main-view");
    connect(mainThread_->worker(), &RenderWorker::ready, this, &MainWindow::onMainReady);
    for (size_t i = 0; i < kThumbWorkers; ++i) {
      thumbThreads_.push_back(
          std::make_unique<RenderThread>(space, QString("explorer-thumbnails-%1").arg(i)));
      RenderWorker* worker = thumbThreads_.back()->worker();
      connect(worker, &RenderWorker::ready, this, &MainWindow::onThumbReady);
      connect(worker, &RenderWorker::batchDone, this,
              [this, i](quint64 generation) { onThumbBatchDone(i, generation); });
    }
    thumbGenerations_.assign(kThumbWorkers, 0);
  } else {
    mainThread_->worker()->setSpace(space);
    for (const auto& thread : thumbThreads_) thread->worker()->setSpace(space);
  }
  thumbCache_.clear();
  thumbCacheOrder_.clear();
  controller_ = std::make_unique<ExplorerController>(space, log_.get());
  connect(controller_.get(), &ExplorerController::stateChanged, this, &MainWindow::onStateChanged);
  connect(controller_.get(), &ExplorerController::failed, this,
          [this](const QString& m) { statusBar()->showMessage(m, 10000); });
  QUndoStack* undo = controller_->undoStack();
  connect(undo, &QUndoStack::canUndoChanged, undoAction_, &QAction::setEnabled);
  connect(undo, &QUndoStack::canRedoChanged, redoAction_, &QAction::setEnabled);
  connect(undo, &QUndoStack::undoTextChanged, this,
          [this](const QString& t) { undoAction_->setText("&Undo " + t); });
  connect(undo, &QUndoStack::redoTextChanged, this,
          [this](const QString& t) { redoAction_->setText("&Redo " + t); });
  undoAction_->setEnabled(false);
  redoAction_->setEnabled(false);
  sliders_->setSpec(space->spec());
  positioning_->setBox(space->box());
  presets_->clear();
  presets_->addItem("Jump to a preset...");
  for (const Preset& p : space->model().presets()) {
    presets_->addItem(QString::fromStdString(p.name));
    presets_->setItemData(presets_->count() - 1, QString::fromStdString(p.description), Qt::ToolTipRole);
  }
  mapHover_.clear();
  openMap();
  setWindowTitle(QString("ProcSpace explorer - %1 (%2)")
                     .arg(QString::fromStdString(space->model().name()),
                          QDir::toNativeSeparators(QString::fromStdString(space->bundle_dir()))));
  onStateChanged();
}

QString MainWindow::openBundle(const QString& dir, bool quiet) {
  try {
    setSpace(ModelSpace::open(dir.toStdString()));
    addRecent(QFileInfo(dir).absoluteFilePath());
    if (controller_) controller_->logAction("file", "open bundle " + dir);
    return {};
  } catch (const std::exception& e) {
    const QString message =
        QString("Cannot open the bundle %1:\n%2").arg(dir, QString::fromStdString(e.what()));
    if (quiet)
      printError(message);
    else
      showError("Cannot open bundle", message);
    if (!controller_) view_->setMessage(message + "\n\nOpen another bundle with File > Open bundle...");
    return message;
  }
}

QString MainWindow::openSession(const QString& path, bool quiet) {
  try {
    const Session session = read_session(path.toStdString());
    QString bundle = QString::fromStdString(session.bundle_path);
    if (QFileInfo(bundle).isRelative()) bundle = QFileInfo(path).absoluteDir().filePath(bundle);
    if (!space_ || QFileInfo(bundle).canonicalFilePath() !=
                       QFileInfo(QString::fromStdString(space_->bundle_dir())).canonicalFilePath()) {
      const QString error = openBundle(bundle, quiet);
      if (!error.isEmpty()) return error;
    }
    controller_->resetState(session.state);
    lastSavedSessionPath_ = path;
    addRecent(QFileInfo(path).absoluteFilePath());
    controller_->logAction("file", "open session " + path);
    return {};
  } catch (const std::exception& e) {
    const QString message =
        QString("Cannot open the session %1:\n%2").arg(path, QString::fromStdString(e.what()));
    if (quiet)
      printError(message);
    else
      showError("Cannot open session", message);
    return message;
  }
}

QStringList MainWindow::presetNames() const {
  QStringList names;
  if (controller_)
    for (int i = 1; i < presets_->count(); ++i) names << presets_->itemText(i);
  return names;
}

QString MainWindow::choosePreset(const QString& name) {
  if (!controller_) return "no bundle is open";
  const int item = presets_->findText(name);
  if (item <= 0)
    return QString("the '%1' model has no preset '%2' (presets: %3)")
        .arg(QString::fromStdString(space_->model().name()), name, presetNames().join(", "));
  try {
    presets_->setCurrentIndex(item);
    controller_->jumpToPreset(item - 1);
    return {};
  } catch (const std::exception& e) {
    return QString::fromStdString(e.what());
  }
}

void MainWindow::saveSession() {
  if (!controller_) return;
  QString path = lastSavedSessionPath_;
  if (path.isEmpty())
    path = QFileDialog::getSaveFileName(this, "Save session", "session.json", "Sessions (*.json)");
  if (path.isEmpty()) return;
  guarded([&] {
    write_session({QFileInfo(QString::fromStdString(space_->bundle_dir())).absoluteFilePath().toStdString(),
                   controller_->state()},
                  path.toStdString());
    lastSavedSessionPath_ = path;
    addRecent(QFileInfo(path).absoluteFilePath());
    statusBar()->showMessage("Saved " + path, 5000);
    controller_->logAction("file", "save session " + path);
  });
}

void MainWindow::exportMesh() {
  if (!controller_) return;
  if (exporter_->busy()) {
    statusBar()->showMessage("An export is still running", 5000);
    return;
  }
  const QString path = QFileDialog::getSaveFileName(
      this, "Export mesh", "model.glb", "glTF binary (*.glb);;Wavefront OBJ (*.obj);;PLY (*.ply)");
  if (path.isEmpty()) return;
  guarded([&] { startExport(currentParams(), path); });
}

void MainWindow::startExport(const Params& raw, const QString& path) {
  if (!exporter_->start(space_, raw, path)) throw Error("an export is still running");
  exportProgress_->show();
  statusBar()->showMessage("Exporting " + path + "...");
}

void MainWindow::exportParams() {
  if (!controller_) return;
  const QString path =
      QFileDialog::getSaveFileName(this, "Export params", "params.json", "Params JSON (*.json)");
  if (path.isEmpty()) return;
  guarded([&] {
    write_params_json(space_->model(), currentParams(), path.toStdString());
    statusBar()->showMessage("Exported " + path, 5000);
    controller_->logAction("file", "export params " + path);
  });
}

void MainWindow::addRecent(const QString& path) {
  QSettings settings("ProcSpace", "explorer");
  QStringList recent = settings.value("recentFiles").toStringList();
  recent.removeAll(path);
  recent.prepend(path);
  while (recent.size() > kMaxRecent) recent.removeLast();
  settings.setValue("recentFiles", recent);
  updateRecentMenu();
}

void MainWindow::updateRecentMenu() {
  recentMenu_->clear();
  const QStringList recent = QSettings("ProcSpace", "explorer").value("recentFiles").toStringList();
  for (const QString& path : recent)
    recentMenu_->addAction(path, this, [this, path] {
      QFileInfo(path).isDir() ? (void)openBundle(path) : (void)openSession(path);
    });
  recentMenu_->setEnabled(!recent.isEmpty());
}

void MainWindow::onStateChanged() {
  if (!controller_) return;
  const ExplorerState& s = controller_->state();
  {
    const QSignalBlocker block(step_);
    step_->setValue(s.step);
  }
  requestMainView();
  // The side panes change with the frame of the new state (onMainViewCurrent): one window change per press.
  // (It saved a whole-window GL composition with the former QOpenGLWidget; now both ways measure the same.)
  if (centralViewVisible())
    panesStale_ = true;
  else
    refreshPanes();
  // The main view first: thumbnails are requested once it shows this state (onMainViewCurrent), so the
  // thumbnail workers do not compete with it for the CPU (and a drag renders no stale thumbnails).
  thumbsWanted_ = true;
  thumbsPending_ = true;
  checkModelChanged();
}

bool MainWindow::centralViewVisible() const {
  const int tab = tabs_->currentIndex();
  const MeshView* view = tab == kSlidersTab ? sliders_->view() : tab == kMapTab ? map_->view() : view_;
  return view->isVisible() && view->glProblem().isEmpty();
}

void MainWindow::refreshPanes() {
  panesStale_ = false;
  if (!controller_) return;
  const ExplorerState& s = controller_->state();
  latentLabel_->setText(QString("z = %1   step %2   %3 saved")
                            .arg(pointText(s.current))
                            .arg(s.step, 0, 'f', 2)
                            .arg(s.saved.size()));
  positioning_->setPoint(s.current);
  map_->setSelection(s.map);
  for (ArrowTile* tile : arrows_) tile->setAtEdge(controller_->navigator().next(tile->move()) == s.current);
  // Gallery and interpolation corners, rebuilt only when the saved models changed (an arrow press or a drag
  // step leaves them as they are): names now, thumbnails from the cache or when rendered.
  if (s.saved != shownSaved_) {
    shownSaved_ = s.saved;
    QStringList names;
    QList<QImage> thumbs;
    for (const SavedModel& m : s.saved) {
      names << QString::fromStdString(m.name);
      thumbs << thumbCache_.value(thumbKey(m.latent));
    }
    const int row = gallery_->currentRow();
    gallery_->clear();
    for (int i = 0; i < names.size(); ++i) {
      auto* item = new QListWidgetItem(names[i], gallery_);
      if (!thumbs[i].isNull()) item->setIcon(QIcon(QPixmap::fromImage(thumbs[i])));
      item->setToolTip(pointText(s.saved[size_t(i)].latent));
    }
    if (row >= 0 && row < gallery_->count()) gallery_->setCurrentRow(row);
    interpolation_->setModels(names, thumbs);
  }
  if (tabs_->currentIndex() == kSlidersTab && !s.sliders.empty()) sliders_->setValues(s.sliders);
}

void MainWindow::onMainViewCurrent() {
  mainShownMs_ = double(mainRequested_.nsecsElapsed()) / 1e6;
  mainShowsCurrent_ = true;
  if (panesStale_) refreshPanes();
  emit mainViewUpdated();
  if (thumbsWanted_) {
    thumbsWanted_ = false;
    requestThumbnails();
  }
}

void MainWindow::checkModelChanged() {
  if (!controller_) return;
  Params now;
  try {
    now = currentParams();
  } catch (const std::exception&) {
    return;  // nothing valid to compare; the views report the error
  }
  if (now == lastParams_) return;
  lastParams_ = std::move(now);
  emit modelChanged();
}

Interface MainWindow::currentInterface() const {
  switch (tabs_->currentIndex()) {
    case kSlidersTab:
      return Interface::Sliders;
    case kMapTab:
      return Interface::Map;
    default:
      return Interface::Navigation;
  }
}

void MainWindow::showInterface(Interface which) {
  tabs_->setCurrentIndex(which == Interface::Sliders ? kSlidersTab
                         : which == Interface::Map   ? kMapTab
                                                     : kLatentTab);
}

Params MainWindow::currentParams() const {
  if (!controller_) throw Error("no bundle is open");
  const ExplorerState& s = controller_->state();
  if (currentInterface() == Interface::Sliders && !s.sliders.empty())
    return space_->spec().denormalize(s.sliders);
  if (currentInterface() == Interface::Map && !s.map.empty()) return space_->spec().denormalize(s.map);
  return space_->decode(s.current);
}

void MainWindow::setStudyMode(Interface only) {
  const int tab = only == Interface::Sliders ? kSlidersTab : only == Interface::Map ? kMapTab : kLatentTab;
  studyTab_ = tab;
  tabs_->setTabEnabled(tab, true);
  tabs_->setCurrentIndex(tab);
  studyMode_ = true;
  for (int i = 0; i < tabs_->count(); ++i) {
    tabs_->setTabVisible(i, i == tab);
    tabs_->setTabEnabled(i, i == tab);
  }
  tabs_->tabBar()->hide();
  for (QAction* a : studyHidden_) {
    a->setVisible(false);
    a->setEnabled(false);  // shortcuts of hidden actions must not fire either
  }
  sliders_->setBackToLatentVisible(false);
  presetsRow_->setVisible(false);  // a study task starts from its own model, not a preset
  navigationToolbar_->setVisible(only == Interface::Navigation);
  navigationToolbar_->toggleViewAction()->setEnabled(false);
  checkModelChanged();
}

void MainWindow::openMap() {
  const ProceduralModel& model = space_->model();
  try {
    if (!landmarks_) {
      const QString path =
          options_.landmarksPath.isEmpty()
              ? QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) + "/landmarks.sqlite"
              : options_.landmarksPath;
      QDir().mkpath(QFileInfo(path).absolutePath());
      landmarks_ = std::make_unique<kde::LandmarkStore>(path.toStdString());
      landmarksPath_ = path;
    }
    const size_t seeded = landmarks_->seed_presets(model);
    QElapsedTimer clock;
    clock.start();
    auto map = kde::MapSession::open(*landmarks_, model);
    map_->setLayoutStore(studyMode_ ? nullptr
                                    : landmarks_.get());  // operators edit the layout, not participants
    const size_t n = landmarks_->count(model.name());
    map_->setModel(std::move(map), space_->spec(),
                   QString("%1 landmarks of %2 in %3 (%4 presets added now); density built in %5 ms")
                       .arg(n)
                       .arg(QString::fromStdString(model.name()))
                       .arg(QDir::toNativeSeparators(landmarksPath_))
                       .arg(seeded)
                       .arg(clock.elapsed()));
  } catch (const std::exception& e) {
    map_->setModel(nullptr, space_->spec(),
                   "The design map is not available:\n" + QString::fromStdString(e.what()));
  }
}

void MainWindow::addLandmark(const Params& raw) {
  if (!landmarks_ || !space_) return;
  landmarks_->add(space_->model(), raw, kde::LandmarkSource::kUser);
  map_->addLandmark(space_->spec().normalize(raw));
  if (controller_) controller_->logAction("map", "save landmark");
  statusBar()->showMessage("Saved to the design map's landmarks (" + landmarksPath_ + ")", 5000);
}

void MainWindow::requestMainView() {
  if (!controller_ || !mainThread_) return;
  const ExplorerState& s = controller_->state();
  RenderJob job;
  const bool sliders = tabs_->currentIndex() == kSlidersTab && !s.sliders.empty();
  const bool map = tabs_->currentIndex() == kMapTab;
  MeshView* view = sliders ? sliders_->view() : map ? map_->view() : view_;
  job.id = sliders ? kSliderId : map ? kMapId : kMainId;
  job.latent = s.current;
  if (sliders) job.raw = space_->spec().denormalize(s.sliders);
  // The map shows the model under the cursor while hovering (2008 §5), otherwise the selected one.
  if (map && !mapHover_.empty()) job.raw = space_->spec().denormalize(mapHover_);
  if (map && mapHover_.empty() && !s.map.empty()) job.raw = space_->spec().denormalize(s.map);
  job.meshOnly = true;
  mainRequested_.start();
  mainGeneration_ = mainThread_->worker()->submit({job});
  mainShowsCurrent_ = false;
  if (!view->hasMesh()) view->setMessage("Generating the model...");
}

void MainWindow::onMainReady(const RenderResult& r) {
  if (r.generation < shownGeneration_) return;
  shownGeneration_ = r.generation;
  if (r.generation == mainGeneration_) meshReadyMs_ = double(mainRequested_.nsecsElapsed()) / 1e6;
  MeshView* view = r.id == kSliderId ? sliders_->view() : r.id == kMapId ? map_->view() : view_;
  timingLabel_->setText(QString("decode %1 ms, mesh %2 ms, pack %3 ms")
                            .arg(r.decode_ms, 0, 'f', 1)
                            .arg(r.generate_ms, 0, 'f', 1)
                            .arg(r.render_ms, 0, 'f', 1));
  if (!r.mesh) {
    view->setMesh(nullptr, 0);
    view->setMessage("Cannot show this model:\n" + r.error);
    emit mainViewShown();
    if (r.generation == mainGeneration_) onMainViewCurrent();
    return;
  }
  view->setMesh(r.mesh, r.generation);  // onMeshShown() follows when the frame is on screen
}

void MainWindow::onMeshShown(quint64 generation) {
  if (generation == 0) return;
  if (panesStale_) refreshPanes();  // also during a drag, whose newest state is rarely the one shown
  emit mainViewShown();
  if (generation == mainGeneration_) onMainViewCurrent();
}

QString MainWindow::glProblem() const {
  const QString a = view_->glProblem();
  return a.isEmpty() ? sliders_->view()->glProblem() : a;
}

QString MainWindow::thumbKey(const Eigen::VectorXf& z) const {
  QString key = QString::number(ArrowTile::kThumbSize);
  for (Eigen::Index i = 0; i < z.size(); ++i) key += ":" + QString::number(z[i], 'f', 5);
  return key;
}

void MainWindow::requestThumbnails() {
  if (!controller_ || thumbThreads_.empty()) return;
  if (tabs_->currentIndex() == kMapTab) {
    // The map's icons, rendered from their params (RenderJob::raw).
    std::vector<RenderJob> jobs;
    for (Params& raw : map_->missingThumbnails()) {
      RenderJob job;
      job.id = kMapIconIdBase + int(jobs.size());
      job.raw = std::move(raw);
      job.width = job.height = ArrowTile::kThumbSize;
      jobs.push_back(std::move(job));
    }
    submitThumbnails(std::move(jobs));
    return;
  }
  const ExplorerState& s = controller_->state();
  std::vector<std::pair<int, Eigen::VectorXf>> wanted;
  for (size_t t = 0; t < arrows_.size(); ++t) {
    wanted.emplace_back(kArrowIdBase + 2 * int(t), controller_->navigator().next(arrows_[t]->move()));
    wanted.emplace_back(kArrowIdBase + 2 * int(t) + 1, controller_->navigator().last(arrows_[t]->move()));
  }
  for (size_t i = 0; i < s.saved.size(); ++i) wanted.emplace_back(kSavedIdBase + int(i), s.saved[i].latent);
  thumbTargets_.clear();
  std::vector<RenderJob> jobs;
  QSet<QString> queued;
  for (const auto& [id, z] : wanted) {
    const QString key = thumbKey(z);
    thumbTargets_.insert(id, key);
    if (id >= kSavedIdBase) continue;  // saved thumbnails are applied in onStateChanged / onThumbReady
    const auto it = thumbCache_.constFind(key);
    if (it != thumbCache_.constEnd()) {
      ArrowTile* tile = arrows_[size_t((id - kArrowIdBase) / 2)];
      (id % 2 == 0) ? tile->setNext(*it) : tile->setLast(*it);
    }
  }
  for (const auto& [id, z] : wanted) {
    const QString key = thumbKey(z);
    if (thumbCache_.contains(key) || queued.contains(key)) continue;
    queued.insert(key);
    RenderJob job;
    job.id = id;
    job.latent = z;
    job.width = job.height = ArrowTile::kThumbSize;
    jobs.push_back(std::move(job));
  }
  submitThumbnails(std::move(jobs));
}

void MainWindow::submitThumbnails(std::vector<RenderJob> jobs) {
  thumbsPending_ = !jobs.empty();
  if (jobs.empty()) QTimer::singleShot(0, this, &MainWindow::thumbnailsDone);
  std::vector<std::vector<RenderJob>> shares(thumbThreads_.size());
  for (size_t j = 0; j < jobs.size(); ++j) shares[j % shares.size()].push_back(std::move(jobs[j]));
  for (size_t i = 0; i < shares.size(); ++i) {
    // Every worker gets its share, an empty one too: that cancels what it still had queued.
    const bool any = !shares[i].empty();
    const uint64_t generation = thumbThreads_[i]->worker()->submit(std::move(shares[i]));
    thumbGenerations_[i] = any ? generation : 0;
  }
}

void MainWindow::onThumbReady(const RenderResult& r) {
  if (r.image.isNull()) return;  // the main view reports errors; a thumbnail stays empty
  if (r.id >= kMapIconIdBase) {
    map_->setThumbnail(r.raw, r.image);
    return;
  }
  const QString key = thumbKey(r.latent);
  if (!thumbCache_.contains(key)) {
    thumbCache_.insert(key, r.image);
    thumbCacheOrder_ << key;
    while (thumbCacheOrder_.size() > kThumbCacheSize) thumbCache_.remove(thumbCacheOrder_.takeFirst());
  }
  bool savedChanged = false;
  for (auto it = thumbTargets_.constBegin(); it != thumbTargets_.constEnd(); ++it) {
    if (it.value() != key) continue;
    const int id = it.key();
    if (id >= kSavedIdBase) {
      savedChanged = true;
    } else {
      tileImages_.insert(id, r.image);  // shown together (applyTileImages): one window repaint, not twelve
    }
  }
  if (!tileImages_.isEmpty() && !tileTimer_.isActive()) tileTimer_.start();
  if (savedChanged && controller_) {
    const ExplorerState& s = controller_->state();
    QStringList names;
    QList<QImage> thumbs;
    for (size_t i = 0; i < s.saved.size(); ++i) {
      names << QString::fromStdString(s.saved[i].name);
      thumbs << thumbCache_.value(thumbKey(s.saved[i].latent));
      if (int(i) < gallery_->count() && !thumbs.back().isNull())
        gallery_->item(int(i))->setIcon(QIcon(QPixmap::fromImage(thumbs.back())));
    }
    interpolation_->setModels(names, thumbs);
  }
}

void MainWindow::applyTileImages() {
  tileTimer_.stop();
  for (auto it = tileImages_.constBegin(); it != tileImages_.constEnd(); ++it) {
    ArrowTile* tile = arrows_[size_t((it.key() - kArrowIdBase) / 2)];
    (it.key() % 2 == 0) ? tile->setNext(it.value()) : tile->setLast(it.value());
  }
  tileImages_.clear();
}

void MainWindow::onThumbBatchDone(size_t worker, quint64 generation) {
  applyTileImages();
  if (generation != thumbGenerations_[worker]) return;
  thumbGenerations_[worker] = 0;
  if (std::any_of(thumbGenerations_.begin(), thumbGenerations_.end(), [](uint64_t g) { return g != 0; }))
    return;
  thumbsPending_ = false;
  emit thumbnailsDone();
}

void MainWindow::onTabChanged(int index) {
  if (studyMode_ && index != studyTab_) {
    tabs_->setCurrentIndex(studyTab_);  // a participant keeps the one interface of the study
    return;
  }
  const int from = previousTab_;
  previousTab_ = index;
  if (!controller_) return;
  guarded([&] {
    if (index == kMapTab) {
      mapHover_.clear();
      requestMainView();
      requestThumbnails();
    }
    if (index == kSlidersTab) {
      // The sliders start at the current latent model.
      controller_->setSliders(space_->decode_unit(controller_->state().current), controller_->beginGesture());
      sliders_->setValues(controller_->state().sliders);
      requestMainView();
    } else if (index == kLatentTab && from == kSlidersTab) {
      const Reconstruction r = controller_->slidersToLatent();
      const QString text = QString(
                               "Nearest latent point %1: the decoded model differs from the slider model by "
                               "RMS %2, at most %3 (%4), in normalized parameter units.")
                               .arg(pointText(r.latent))
                               .arg(r.rms, 0, 'f', 3)
                               .arg(r.max_abs, 0, 'f', 3)
                               .arg(QString::fromStdString(r.worst_param));
      sliders_->setReconstructionText(text);
      statusBar()->showMessage(text, 15000);
      requestMainView();
    }
    checkModelChanged();
  });
}

bool MainWindow::isIdle() const {
  return controller_ && mainShowsCurrent_ && !thumbsPending_;
}

int MainWindow::runBench() {
  if (!controller_) {
    std::fprintf(stderr, "procspace-explorer --bench: no bundle is open\n");
    return 2;
  }
  auto waitUntil = [this](const std::function<bool()>& done, int timeoutMs) {
    QElapsedTimer t;
    t.start();
    while (!done()) {
      if (t.elapsed() > timeoutMs) return false;
      QEventLoop loop;
      QTimer::singleShot(5, &loop, &QEventLoop::quit);
      connect(this, &MainWindow::mainViewUpdated, &loop, &QEventLoop::quit);
      connect(this, &MainWindow::thumbnailsDone, &loop, &QEventLoop::quit);
      loop.exec();
    }
    return true;
  };
  if (!waitUntil([this] { return isIdle(); }, 120000)) return 3;

  std::vector<double> arrow, thumbs, cold, ready, shown;
  std::vector<int> rendered;
  constexpr int kTrials = 15;
  for (int i = 0; i < kTrials; ++i) {
    controller_->randomize(1000 + uint64_t(i));
    if (!waitUntil([this] { return isIdle(); }, 60000)) return 3;
    Move m = kMoves[size_t(i) % std::size(kMoves)];
    if (controller_->navigator().next(m) == controller_->state().current) m.direction = -m.direction;
    const int cachedBefore = int(thumbCache_.size());
    QElapsedTimer t;
    t.start();
    controller_->move(m);
    bool mainDone = false;
    QMetaObject::Connection c = connect(this, &MainWindow::mainViewUpdated, this, [&] {
      if (!mainDone) arrow.push_back(double(t.nsecsElapsed()) / 1e6);
      mainDone = true;
    });
    if (!waitUntil([&] { return mainDone && !thumbsPending_; }, 60000)) return 3;
    disconnect(c);
    ready.push_back(meshReadyMs_);
    shown.push_back(mainShownMs_ - meshReadyMs_);
    thumbs.push_back(double(t.nsecsElapsed()) / 1e6);
    rendered.push_back(int(thumbCache_.size()) - cachedBefore);
    // Cold: all 12 arrow thumbnails of this point rendered again.
    thumbCache_.clear();
    thumbCacheOrder_.clear();
    t.restart();
    requestThumbnails();
    if (!waitUntil([&] { return !thumbsPending_; }, 60000)) return 3;
    cold.push_back(double(t.nsecsElapsed()) / 1e6);
  }
  std::printf("bench: %d trials, GL main view %dx%d px, thumbnails %dx%d px (%s)\n", kTrials,
              int(view_->width() * view_->devicePixelRatioF()),
              int(view_->height() * view_->devicePixelRatioF()), ArrowTile::kThumbSize, ArrowTile::kThumbSize,
              qPrintable(QString::fromStdString(space_->model().name())));
  std::printf("arrow press -> updated main view: median %.1f ms, p90 %.1f ms\n", median(arrow),
              percentile(arrow, 0.9));
  std::printf(
      "  of which request -> packed mesh back from the worker (decode, generate, pack): median %.1f ms; mesh "
      "back -> GL frame on screen (upload, draw, window composition): median %.1f ms\n",
      median(ready), median(shown));
  std::vector<double> renderedD(rendered.begin(), rendered.end());
  std::printf(
      "arrow press -> all 12 thumbnails refreshed (median %.0f new, rest cached): median %.1f ms, p90 %.1f "
      "ms\n",
      median(renderedD), median(thumbs), percentile(thumbs, 0.9));
  std::printf(
      "12 thumbnails re-rendered (image cache cleared, meshes still cached): median %.1f ms, p90 %.1f ms\n",
      median(cold), percentile(cold, 0.9));

  // Interpolation: four saved models, the handle dragged around a circle at 60 input events per second.
  for (int i = 0; i < 4; ++i) {
    controller_->randomize(2000 + uint64_t(i));
    controller_->saveCurrent(QString("bench %1").arg(i + 1));
  }
  if (!waitUntil([this] { return isIdle(); }, 60000)) return 3;
  int updates = 0;
  QMetaObject::Connection c = connect(this, &MainWindow::mainViewShown, this, [&] { ++updates; });
  int inputs = 0;
  dragKey_ = controller_->beginGesture();
  QElapsedTimer t;
  t.start();
  QTimer drag;
  connect(&drag, &QTimer::timeout, this, [&] {
    const double a = 0.004 * double(t.elapsed());
    interpolation_->dragTo(Eigen::Vector2d(0.6 * std::cos(a), 0.6 * std::sin(a)));
    ++inputs;
  });
  drag.start(16);
  waitUntil([&] { return t.elapsed() > 4000; }, 10000);
  drag.stop();
  const double seconds = double(t.elapsed()) / 1000.0;
  disconnect(c);
  std::printf(
      "interpolation drag: %.1f main-view updates/s (%d input events/s; each update shows the newest "
      "blend that was requested when its render started)\n",
      updates / seconds, int(inputs / seconds));
  return 0;
}

}  // namespace procspace::explorer
