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

#include "main_window_ids.hpp"
#include "procspace/explorer/app.hpp"
#include "procspace/explorer/map_pane.hpp"
#include "procspace/explorer/mesh_exporter.hpp"
#include "procspace/explorer/sliders_pane.hpp"
#include "procspace/explorer/widgets.hpp"
#include "procspace/models/params_io.hpp"

namespace procspace::explorer {
using namespace main_window_ids;
namespace {

constexpr int kMaxRecent = 8;

QString pointText(const Eigen::VectorXf& z) {
  QStringList parts;
  for (Eigen::Index i = 0; i < z.size(); ++i) parts << QString::number(z[i], 'f', 3);
  return "(" + parts.join(", ") + ")";
}

}  // namespace

MainWindow::MainWindow(WindowOptions options, QWidget* parent)
    : QMainWindow(parent), options_(std::move(options)), thumbnails_(ArrowTile::kThumbSize) {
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

void MainWindow::setSpace(std::shared_ptr<const train::ModelSpace> space) {
  space_ = space;
  meshes_ = std::make_shared<MeshCache>();
  if (!mainThread_) {
    mainThread_ = std::make_unique<RenderThread>(space, meshes_, "explorer-main-view");
    connect(mainThread_->worker(), &RenderWorker::ready, this, &MainWindow::onMainReady);
    for (size_t i = 0; i < kThumbWorkers; ++i) {
      thumbThreads_.push_back(
          std::make_unique<RenderThread>(space, meshes_, QString("explorer-thumbnails-%1").arg(i)));
      RenderWorker* worker = thumbThreads_.back()->worker();
      connect(worker, &RenderWorker::ready, this, &MainWindow::onThumbReady);
      connect(worker, &RenderWorker::batchDone, this,
              [this, i](quint64 generation) { onThumbBatchDone(i, generation); });
    }
    thumbGenerations_.assign(kThumbWorkers, 0);
  } else {
    mainThread_->worker()->setSpace(space, meshes_);
    for (const auto& thread : thumbThreads_) thread->worker()->setSpace(space, meshes_);
  }
  thumbnails_.clear();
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
    setSpace(train::ModelSpace::open(dir.toStdString()));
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
      thumbs << thumbnails_.find(thumbnails_.key(m.latent));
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
  slowMainTimer_.stop();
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

study::Interface MainWindow::currentInterface() const {
  switch (tabs_->currentIndex()) {
    case kSlidersTab:
      return study::Interface::kSliders;
    case kMapTab:
      return study::Interface::kMap;
    default:
      return study::Interface::kNavigation;
  }
}

void MainWindow::showInterface(study::Interface which) {
  tabs_->setCurrentIndex(which == study::Interface::kSliders ? kSlidersTab
                         : which == study::Interface::kMap   ? kMapTab
                                                             : kLatentTab);
}

Params MainWindow::currentParams() const {
  if (!controller_) throw Error("no bundle is open");
  const ExplorerState& s = controller_->state();
  if (currentInterface() == study::Interface::kSliders && !s.sliders.empty())
    return space_->spec().denormalize(s.sliders);
  if (currentInterface() == study::Interface::kMap && !s.map.empty())
    return space_->spec().denormalize(s.map);
  return space_->decode(s.current);
}

void MainWindow::setStudyMode(study::Interface only) {
  const int tab = only == study::Interface::kSliders ? kSlidersTab
                  : only == study::Interface::kMap   ? kMapTab
                                                     : kLatentTab;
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
  navigationToolbar_->setVisible(only == study::Interface::kNavigation);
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
  MeshView* view = currentView();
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
  slowMainTimer_.start();
}

MeshView* MainWindow::currentView() const {
  const bool sliders =
      tabs_->currentIndex() == kSlidersTab && controller_ && !controller_->state().sliders.empty();
  return sliders ? sliders_->view() : tabs_->currentIndex() == kMapTab ? map_->view() : view_;
}

void MainWindow::onMainReady(const RenderResult& r) {
  if (r.generation < shownGeneration_) return;
  shownGeneration_ = r.generation;
  if (r.generation == mainGeneration_) {
    meshReadyMs_ = double(mainRequested_.nsecsElapsed()) / 1e6;
    slowMainTimer_.stop();  // it is made: no "Generating..." over it while its frame is on the way
  }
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
      const train::Reconstruction r = controller_->slidersToLatent();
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

}  // namespace procspace::explorer
