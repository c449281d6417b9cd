// The explorer window (Yumer et al. 2015, Figure 2): latent navigation in the centre with six arrows and
// their next/last thumbnails, the parametric positioning frame, the saved-models gallery and the
// interpolation pane; a sliders mode (the conventional interface) and a place for the design map mode.
#pragma once
#include <QElapsedTimer>
#include <QHash>
#include <QListWidget>
#include <QMainWindow>
#include <QTabWidget>
#include <QTimer>
#include <memory>

#include "procspace/explorer/explorer_controller.hpp"
#include "procspace/explorer/render_worker.hpp"
#include "procspace/explorer/thumbnail_cache.hpp"
#include "procspace/sampling/kde/landmark_store.hpp"
#include "procspace/study/study.hpp"

class QDoubleSpinBox;
class QComboBox;
class QLabel;
class QMenu;
class QProgressBar;
class QToolBar;

namespace procspace::explorer {

class ArrowTile;
class MeshExporter;
class InterpolationPane;
class MapPane;
class MeshView;
class PositioningPane;
class SlidersPane;

struct WindowOptions {
  QString logPath;        // empty: no interaction log
  QString landmarksPath;  // the design map's landmark store; empty: AppDataLocation/landmarks.sqlite
  bool prefetch = true;   // make the shapes two steps ahead along every arrow once the thumbnails are done
};

class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  explicit MainWindow(WindowOptions options, QWidget* parent = nullptr);
  ~MainWindow() override;

  // Opens a bundle; on failure shows a dialog saying what is wrong (unless quiet) and keeps the window
  // usable with whatever was open before. Returns the error message, empty on success.
  QString openBundle(const QString& dir, bool quiet = false);
  QString openSession(const QString& path, bool quiet = false);
  // Chooses the model's preset `name` in the Presets list (as a click does): jumps to its encoded point.
  // Returns the error message (unknown preset, no bundle), empty on success.
  QString choosePreset(const QString& name);
  QStringList presetNames() const;  // the open model's presets, in order (empty without a bundle)
  ExplorerController* controller() const { return controller_.get(); }
  // Whether the main view shows the current point and every thumbnail is rendered.
  bool isIdle() const;
  // Why the model views cannot draw (no GL context, shaders); empty when they can (or cannot tell yet).
  QString glProblem() const;

  // Latency figures measured in this running window (prints them to stdout). Returns 0 on success.
  int runBench();

  // User-study mode: shows only `only`'s tab and panes and hides the tab bar, the model switch, randomize,
  // open/recent/export menus and the sliders' way back to the latent view; undo/redo and the view stay.
  // One-way for the window's life.
  void setStudyMode(study::Interface only);
  bool inStudyMode() const { return studyMode_; }
  // The interface whose tab is shown; showInterface switches to it (refused in study mode).
  study::Interface currentInterface() const;
  void showInterface(study::Interface which);
  // The raw params of the model now selected in the shown interface (a map hover preview is not a
  // selection). Throws Error when no bundle is open.
  Params currentParams() const;
  // Writes raw's mesh to path on a worker (File > Export mesh without the dialog); exportFinished follows.
  // Throws Error while another export runs.
  void startExport(const Params& raw, const QString& path);

 signals:
  void mainViewUpdated();  // the main view shows the newest requested point
  void mainViewShown();    // any new main-view image was shown (also older in-flight ones)
  void thumbnailsDone();
  void modelChanged();
  void exportFinished(const QString& path,
                      const QString& error);  // error empty on success  // currentParams() changed (any
                                              // interface, a tab switch or another bundle)

 private:
  void buildUi();
  void buildMenus();
  void onStateChanged();
  void requestMainView();
  void requestThumbnails();
  void onMainReady(const RenderResult& result);
  void onMeshShown(quint64 generation);
  void onMainViewCurrent();
  void refreshPanes();  // status, positioning, arrows' edge state, gallery, map selection
  bool centralViewVisible() const;
  void applyTileImages();
  void onThumbReady(const RenderResult& result);
  // Deals `jobs` round-robin to the thumbnail workers (each replaces its queued jobs); none: done at once.
  void submitThumbnails(std::vector<RenderJob> jobs);
  void onThumbBatchDone(size_t worker, quint64 generation);
  // Makes the meshes two steps ahead along every arrow (the arrow pressed again) into the shared cache.
  void prefetchAhead();
  void showThumbProgress();
  MeshView* currentView() const;  // the view the main-view requests go to (latent, sliders or map)
  void onTabChanged(int index);
  void showError(const QString& title, const QString& message);
  void saveSession();
  void exportMesh();
  void exportParams();
  void addRecent(const QString& path);
  void updateRecentMenu();
  void guarded(const std::function<void()>& action);
  void checkModelChanged();
  void openMap();
  void addLandmark(const Params& raw);  // to the store and, at once, to the map
  void setSpace(std::shared_ptr<const train::ModelSpace> space);

  WindowOptions options_;
  std::unique_ptr<InteractionLog> log_;
  std::shared_ptr<const train::ModelSpace> space_;
  std::unique_ptr<ExplorerController> controller_;
  std::unique_ptr<RenderThread> mainThread_;
  // Thumbnails are split over these workers (Trees generation is CPU-bound: one worker left a core idle).
  static constexpr size_t kThumbWorkers = 2;
  std::vector<std::unique_ptr<RenderThread>> thumbThreads_;
  std::shared_ptr<MeshCache> meshes_;       // every worker's meshes by params (a new one per model space)
  std::vector<uint64_t> thumbGenerations_;  // per worker: the newest batch; 0 when none is outstanding

  QTabWidget* tabs_ = nullptr;
  MeshView* view_ = nullptr;
  std::vector<ArrowTile*> arrows_;
  PositioningPane* positioning_ = nullptr;
  InterpolationPane* interpolation_ = nullptr;
  QComboBox* coordinates_ = nullptr;
  QListWidget* gallery_ = nullptr;
  QComboBox* presets_ = nullptr;  // the model's presets; choosing one jumps to its encoded point
  QWidget* presetsRow_ = nullptr;
  SlidersPane* sliders_ = nullptr;
  MapPane* map_ = nullptr;
  std::unique_ptr<kde::LandmarkStore> landmarks_;
  QString landmarksPath_;
  std::vector<double> mapHover_;  // M(cursor) while hovering the map; empty otherwise
  QDoubleSpinBox* step_ = nullptr;
  QLabel* latentLabel_ = nullptr;
  MeshExporter* exporter_ = nullptr;
  QProgressBar* exportProgress_ = nullptr;
  QLabel* timingLabel_ = nullptr;
  QLabel* thumbProgress_ = nullptr;  // "thumbnails 3/12" while they are made
  size_t thumbsAsked_ = 0, thumbsMade_ = 0;
  QTimer slowMainTimer_;  // shows "Generating the model..." over a view whose new mesh takes long
  static constexpr int kSlowMainMs = 250;
  QMenu* recentMenu_ = nullptr;
  QAction* undoAction_ = nullptr;
  QAction* redoAction_ = nullptr;
  QToolBar* navigationToolbar_ = nullptr;
  QList<QAction*> studyHidden_;  // actions a study participant must not reach
  bool studyMode_ = false;
  int studyTab_ = 0;
  Params lastParams_;  // currentParams() when modelChanged() was last checked

  QElapsedTimer mainRequested_;   // since the newest main-view request
  double meshReadyMs_ = 0.0;      // its packed mesh came back after this long
  double mainShownMs_ = 0.0;      // its frame was on screen after this long
  uint64_t mainGeneration_ = 0;   // newest main-view request
  uint64_t shownGeneration_ = 0;  // newest result shown
  bool mainShowsCurrent_ = false;
  bool thumbsPending_ = false;
  bool thumbsWanted_ = false;
  bool panesStale_ = false;        // refreshPanes() waits for the main view's frame
  QHash<int, QImage> tileImages_;  // arrow thumbnails not shown yet
  QTimer tileTimer_;               // requested once the main view shows the current state
  int previousTab_ = 0;
  uint64_t dragKey_ = 0;
  uint64_t sliderKey_ = 0;
  QHash<int, QString> thumbTargets_;  // job id -> cache key of the newest batch
  ThumbnailCache thumbnails_;
  QString lastSavedSessionPath_;
  std::vector<SavedModel> shownSaved_;  // what the gallery and interpolation pane show
};

}  // namespace procspace::explorer
