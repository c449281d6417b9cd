// The Design map tab: a map click is one undoable step, landmarks come from a store seeded with the presets,
// and the canvas shows exactly the icons `procspace map` renders for the same store, view and seed.
#include "procspace/explorer/map_pane.hpp"

#include <gtest/gtest.h>

#include <QApplication>
#include <QMouseEvent>
#include <QUndoStack>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../cli/cli_test_support.hpp"
#include "common/random_bundle.hpp"
#include "procspace/explorer/explorer_controller.hpp"
#include "procspace/sampling/kde/landmark_store.hpp"
#include "qt_app.hpp"

namespace procspace::explorer {
namespace {

TEST(MapPane, ClickSelectsUndoably) {
  auto space =
      std::make_shared<const train::ModelSpace>(procspace::testing::make_test_bundle(), "test-bundle");
  const std::string db = std::string(PROCSPACE_BINARY_DIR) + "/test_out/explorer_map/landmarks.sqlite";
  std::filesystem::create_directories(std::filesystem::path(db).parent_path());
  std::filesystem::remove(db);
  kde::LandmarkStore store(db);
  ASSERT_GT(store.seed_presets(space->model()), 0u);
  kde::MapSession m(store.normalized(space->model()));
  m.set_viewport(640, 480);
  ASSERT_EQ(m.dimensions(), space->spec().size());

  ExplorerController c(space, nullptr);
  const ExplorerState before = c.state();
  const Eigen::VectorXd p = m.params_at({320.0, 240.0});
  c.selectOnMap(std::vector<double>(p.data(), p.data() + p.size()));
  ASSERT_EQ(c.state().map.size(), size_t(p.size()));
  EXPECT_EQ(c.state().map[0], p[0]);
  c.undoStack()->undo();
  EXPECT_EQ(c.state(), before);
  c.undoStack()->redo();
  EXPECT_EQ(c.state().map.size(), size_t(p.size()));
  EXPECT_THROW(c.selectOnMap({0.5}), ParamError);
  // A saved model joins the map at once.
  const size_t n = m.map().landmarks().size();
  m.add_landmark(p);
  EXPECT_EQ(m.map().landmarks().size(), n + 1);
}

// `procspace map` and the Design map tab share kde::MapSession: for the same store, size, centre, zoom and
// seed the canvas holds exactly the icons the command wrote (landmark, position, params).
TEST(MapPane, CanvasShowsWhatProcspaceMapRenders) {
  if (!std::filesystem::exists(test::procspace_binary())) GTEST_SKIP() << "procspace is not built";
  testing::qt_app();
  const std::filesystem::path dir = std::string(PROCSPACE_BINARY_DIR) + "/test_out/explorer_map_cli";
  std::filesystem::create_directories(dir);
  const std::string db = (dir / "landmarks.sqlite").string();
  std::filesystem::remove(db);
  const ProceduralModel& containers = model("containers");
  kde::LandmarkStore(db).seed_presets(containers);
  const test::RunResult r = test::run_procspace(
      "map containers --landmarks " + db + " --width 700 --height 500 --at 3 --zoom 2 --seed 5 --json " +
      (dir / "map.json").string() + " --out " + (dir / "map.png").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json cli = nlohmann::json::parse(std::ifstream(dir / "map.json"));

  kde::MapOptions options;
  options.seed = 5;
  kde::MapSession session(kde::LandmarkStore(db).normalized(containers), options);
  session.set_view(session.map().landmarks()[3].position, 2.0);
  MapCanvas canvas;
  canvas.resize(700, 500);
  canvas.setModel(&session);
  canvas.show();
  testing::qt_app().processEvents();
  const std::vector<kde::MapIcon>& icons = canvas.icons();
  ASSERT_EQ(icons.size(), cli["icons"].size());
  EXPECT_FALSE(icons.empty());
  for (size_t i = 0; i < icons.size(); ++i) {
    const nlohmann::json& c = cli["icons"][i];
    EXPECT_EQ(icons[i].landmark, c["landmark"].get<size_t>());
    EXPECT_EQ(icons[i].transient, c["transient"].get<bool>());
    EXPECT_NEAR(icons[i].screen.x(), c["screen"][0].get<double>(), 1e-9);
    EXPECT_NEAR(icons[i].screen.y(), c["screen"][1].get<double>(), 1e-9);
    const std::vector<double> params = c["params"];
    ASSERT_EQ(params.size(), size_t(icons[i].params.size()));
    for (size_t s = 0; s < params.size(); ++s)
      EXPECT_NEAR(icons[i].params[Eigen::Index(s)], params[s], 1e-12);
  }
}

// Layout mode (2009 §4.1): a move is stored, used by the session at once, logged, undone and redone.
TEST(MapPane, LayoutMovesAreStoredUndoableAndLogged) {
  testing::qt_app();
  const std::string db = std::string(PROCSPACE_BINARY_DIR) + "/test_out/explorer_map/layout.sqlite";
  std::filesystem::create_directories(std::filesystem::path(db).parent_path());
  std::filesystem::remove(db);
  const ProceduralModel& containers = model("containers");
  kde::LandmarkStore store(db);
  store.seed_presets(containers);
  MapPane pane;
  pane.resize(900, 600);
  pane.setLayoutStore(&store);
  pane.setModel(kde::MapSession::open(store, containers), containers.spec(), "test");
  pane.show();
  QStringList log;
  QObject::connect(&pane, &MapPane::layoutChanged, [&](const QString& text) { log << text; });
  const int64_t id = pane.model()->store_id(2);
  const Eigen::Vector2d from = pane.model()->map().landmarks()[2].position, to(2.5, -1.5);
  pane.moveLandmark(2, to);
  EXPECT_EQ(pane.model()->map().landmarks()[2].position, to);
  EXPECT_EQ(store.layout(containers).at(id), to);
  ASSERT_EQ(log.size(), 1);
  EXPECT_TRUE(log[0].startsWith(QString("move landmark %1 to 2.5,-1.5").arg(id))) << log[0].toStdString();
  pane.layoutUndo()->undo();
  EXPECT_EQ(pane.model()->map().landmarks()[2].position, from);
  EXPECT_EQ(store.layout(containers).at(id), from);
  pane.layoutUndo()->redo();
  EXPECT_EQ(kde::MapSession::open(store, containers)->map().landmarks()[2].position, to);  // the next session
  // A drag in layout mode that starts on a stored landmark's icon moves that landmark.
  const kde::MapIcon* icon = nullptr;
  for (const kde::MapIcon& i : pane.canvas()->icons())
    if (!i.transient) icon = &i;
  ASSERT_NE(icon, nullptr);
  const size_t dragged = icon->landmark;
  const QPointF start(icon->screen.x(), icon->screen.y()), end = start + QPointF(60.0, 40.0);
  const Eigen::Vector2d target = pane.model()->to_map({end.x(), end.y()});
  pane.canvas()->setLayoutMode(true);
  auto send = [&](QEvent::Type type, const QPointF& at, Qt::MouseButtons buttons) {
    QMouseEvent e(type, at, pane.canvas()->mapToGlobal(at), Qt::LeftButton, buttons, Qt::NoModifier);
    QApplication::sendEvent(pane.canvas(), &e);
  };
  send(QEvent::MouseButtonPress, start, Qt::LeftButton);
  send(QEvent::MouseMove, (start + end) / 2, Qt::LeftButton);
  send(QEvent::MouseMove, end, Qt::LeftButton);
  send(QEvent::MouseButtonRelease, end, Qt::NoButton);
  EXPECT_LT((pane.model()->map().landmarks()[dragged].position - target).norm(), 1e-9);
  EXPECT_LT((store.layout(containers).at(pane.model()->store_id(dragged)) - target).norm(), 1e-9);
  EXPECT_EQ(log.size(), 4);      // the move, its undo and redo, the drag
  pane.setLayoutStore(nullptr);  // a study participant: no layout edits
  pane.moveLandmark(2, from);
  EXPECT_EQ(pane.model()->map().landmarks()[2].position, to);
}

}  // namespace
}  // namespace procspace::explorer
