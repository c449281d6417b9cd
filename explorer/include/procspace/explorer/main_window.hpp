// The explorer window (Yumer et al. 2015, Figure 2): latent navigation in the centre with six arrows and
// their next/last thumbnails, the parametric positioning frame, the saved-models gallery and the
// interpolation pane; a sliders mode (the conventional interface) and a place for the design map mode.
#pragma once
#include <QHash>
#include <QListWidget>
#include <QMainWindow>
#include <QTabWidget>
#include <memory>

#include "procspace/explorer/explorer_controller.hpp"
#include "procspace/explorer/render_worker.hpp"

class QDoubleSpinBox;
class QComboBox;
class QLabel;
class QMenu;

namespace procspace::explorer {

class ArrowTile;
class InterpolationPane;
class MeshView;
class PositioningPane;
class SlidersPane;

struct WindowOptions {
  QString logPath;  // empty: no interaction log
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
  ExplorerController* controller() const { return controller_.get(); }
  // Whether the main view shows the current point and every thumbnail is rendered.
  bool isIdle() const;

  // Latency figures measured in this running window (prints them to stdout). Returns 0 on success.
  int runBench();

 signals:
  void mainViewUpdated();  // the main view shows the newest requested point
  void mainViewShown();    // any new main-view image was shown (also older in-flight ones)
  void thumbnailsDone();

 private:
  void buildUi();
  void buildMenus();
  void onStateChanged();
  void requestMainView();
  void requestThumbnails();
  void onMainReady(const RenderResult& result);
  void onThumbReady(const RenderResult& result);
  void onThumbBatchDone(quint64 generation);
  void onTabChanged(int index);
  void showError(const QString& title, const QString& message);
  void saveSession();
  void exportMesh();
  void exportParams();
  void addRecent(const QString& path);
  void updateRecentMenu();
  void guarded(const std::function<void()>& action);
  void setSpace(std::shared_ptr<const ModelSpace> space);
  QString thumbKey(const Eigen::VectorXf& z) const;

  WindowOptions options_;
  std::unique_ptr<InteractionLog> log_;
  std::shared_ptr<const ModelSpace> space_;
  std::unique_ptr<ExplorerController> controller_;
  std::unique_ptr<RenderThread> mainThread_;
  std::unique_ptr<RenderThread> thumbThread_;

  QTabWidget* tabs_ = nullptr;
  MeshView* view_ = nullptr;
  std::vector<ArrowTile*> arrows_;
  PositioningPane* positioning_ = nullptr;
  InterpolationPane* interpolation_ = nullptr;
  QComboBox* coordinates_ = nullptr;
  QListWidget* gallery_ = nullptr;
  SlidersPane* sliders_ = nullptr;
  QDoubleSpinBox* step_ = nullptr;
  QLabel* latentLabel_ = nullptr;
  QLabel* timingLabel_ = nullptr;
  QMenu* recentMenu_ = nullptr;
  QAction* undoAction_ = nullptr;
  QAction* redoAction_ = nullptr;

  uint64_t mainGeneration_ = 0;   // newest main-view request
  uint64_t shownGeneration_ = 0;  // newest result shown
  bool mainShowsCurrent_ = false;
  uint64_t thumbGeneration_ = 0;
  bool thumbsPending_ = false;
  int previousTab_ = 0;
  uint64_t dragKey_ = 0;
  uint64_t sliderKey_ = 0;
  QHash<int, QString> thumbTargets_;   // job id -> cache key of the newest batch
  QHash<QString, QImage> thumbCache_;  // cache key -> thumbnail
  QStringList thumbCacheOrder_;
  QString lastSavedSessionPath_;
};

}  // namespace procspace::explorer
