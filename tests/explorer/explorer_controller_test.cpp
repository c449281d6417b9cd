#include "procspace/explorer/explorer_controller.hpp"

#include <gtest/gtest.h>

#include "common/test_vectors.hpp"

#include <algorithm>
#include <filesystem>

#include "common/random_bundle.hpp"
#include "procspace/models/error.hpp"

namespace procspace::explorer {
namespace {

std::string out_dir(const std::string& name) {
  const std::string dir = std::string(PROCSPACE_BINARY_DIR) + "/test_out/explorer_controller/" + name;
  std::filesystem::create_directories(std::filesystem::path(dir).parent_path());
  return dir;
}

std::shared_ptr<const train::ModelSpace> test_space() {
  static const std::shared_ptr<const train::ModelSpace> space =
      std::make_shared<const train::ModelSpace>(procspace::testing::make_test_bundle(), "test-bundle");
  return space;
}

TEST(ExplorerController, UndoRedoRestoreExactStates) {
  ExplorerController c(test_space(), nullptr);
  std::vector<ExplorerState> states = {c.state()};
  c.move({0, 1});
  states.push_back(c.state());
  c.setStep(0.25);
  states.push_back(c.state());
  c.move({2, -1});
  states.push_back(c.state());
  c.saveCurrent("first");
  states.push_back(c.state());
  c.randomize(42);
  states.push_back(c.state());
  c.saveCurrent("second");
  states.push_back(c.state());
  c.renameSaved(0, "renamed");
  states.push_back(c.state());
  c.blendSaved({0.5, 0.5}, c.beginGesture());
  states.push_back(c.state());
  c.jumpToSaved(1);
  states.push_back(c.state());
  c.removeSaved(0);
  states.push_back(c.state());
  std::vector<double> sliders = test_space()->decode_unit(c.state().current);
  sliders[0] = 0.0;
  c.setSliders(sliders, c.beginGesture());
  states.push_back(c.state());
  c.slidersToLatent();
  states.push_back(c.state());
  ASSERT_EQ(c.undoStack()->count(), int(states.size()) - 1);
  for (size_t i = states.size() - 1; i > 0; --i) {
    c.undoStack()->undo();
    EXPECT_TRUE(c.state() == states[i - 1]) << "after undoing step " << i;
    EXPECT_EQ(c.navigator().current(), states[i - 1].current);
  }
  for (size_t i = 1; i < states.size(); ++i) {
    c.undoStack()->redo();
    EXPECT_TRUE(c.state() == states[i]) << "after redoing step " << i;
  }
}

TEST(ExplorerController, OneDragIsOneUndoStep) {
  ExplorerController c(test_space(), nullptr);
  c.randomize(1);
  c.saveCurrent("a");
  c.randomize(2);
  c.saveCurrent("b");
  const ExplorerState before = c.state();
  const int count = c.undoStack()->count();
  const uint64_t drag = c.beginGesture();
  for (double t = 0.1; t < 1.0; t += 0.1) c.blendSaved({1.0 - t, t}, drag);
  EXPECT_EQ(c.undoStack()->count(), count + 1);
  c.undoStack()->undo();
  EXPECT_TRUE(c.state() == before);
}

TEST(ExplorerController, MovesStayInTheBoxAndEdgeMovesAddNoStep) {
  ExplorerController c(test_space(), nullptr);
  c.setStep(1.0);
  c.move({1, 1});
  EXPECT_NEAR(c.state().current[1], test_space()->box().max[1], 1e-6f);
  const int count = c.undoStack()->count();
  c.move({1, 1});  // already at the edge: nothing changes, nothing to undo
  EXPECT_EQ(c.undoStack()->count(), count);
  EXPECT_THROW(c.setStep(0.0), Error);
  EXPECT_THROW(c.saveCurrent("  "), Error);
  EXPECT_THROW(c.removeSaved(3), Error);
}

TEST(ExplorerController, ChangesAreLogged) {
  const std::string path = out_dir("log.sqlite");
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
  InteractionLog log(path, "s1");
  ExplorerController c(test_space(), &log);
  c.move({0, -1});
  c.saveCurrent("kept");
  const auto rows = log.rows();
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].pane, "navigation");
  EXPECT_EQ(rows[0].action, "Move -X");
  EXPECT_EQ(rows[1].pane, "gallery");
  ASSERT_EQ(rows[0].latent.size(), 3u);
  EXPECT_NEAR(rows[0].latent[0], c.state().current[0], 1e-6f);
  EXPECT_EQ(rows[0].params.size(), test_space()->spec().size());
}

// Choosing preset X sets the latent point to encode(X) clamped to the box, as one undoable, logged step.
TEST(ExplorerController, ChoosingAPresetJumpsToItsEncodedPoint) {
  const std::string path = out_dir("presets.sqlite");
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
  InteractionLog log(path, "s1");
  // The test bundle, and the same with a box so small that every preset's code is clamped.
  train::Bundle narrow = procspace::testing::make_test_bundle();
  narrow.latent_min.setConstant(-0.01f);
  narrow.latent_max.setConstant(0.01f);
  for (const auto& space : {test_space(), std::make_shared<const train::ModelSpace>(narrow, "narrow")}) {
    ExplorerController c(space, &log);
    const auto& presets = space->model().presets();
    ASSERT_GE(presets.size(), 2u);
    int clamped = 0;
    for (size_t i = 0; i < presets.size(); ++i) {
      const ExplorerState before = c.state();
      c.jumpToPreset(int(i));
      // The test bundle is params-only: encode(X) is the encoder on X's normalized params.
      const std::vector<double> unit = space->spec().normalize(space->model().preset(presets[i].name));
      train::RowMatrixF row(1, Eigen::Index(unit.size()));
      for (size_t j = 0; j < unit.size(); ++j) row(0, Eigen::Index(j)) = float(unit[j]);
      const train::RowMatrixF z = train::encode(space->bundle(), row);
      for (int k = 0; k < space->dimensions(); ++k) {
        const float want = std::clamp(z(0, k), space->box().min[k], space->box().max[k]);
        clamped += want != z(0, k) ? 1 : 0;
        EXPECT_EQ(c.state().current[k], want) << presets[i].name << " axis " << k;
      }
      EXPECT_EQ(c.navigator().current(), c.state().current);
      if (!(c.state() == before)) {
        c.undoStack()->undo();
        EXPECT_TRUE(c.state() == before) << presets[i].name;
        c.undoStack()->redo();
      }
    }
    if (space->bundle_dir() == "narrow") {
      EXPECT_GT(clamped, 0);
    }
    EXPECT_THROW(c.jumpToPreset(-1), Error);
    EXPECT_THROW(c.jumpToPreset(int(presets.size())), Error);
  }
  const auto rows = log.rows();
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows[0].pane, "gallery");
  EXPECT_EQ(rows[0].action, "Preset '" + test_space()->model().presets()[0].name + "'");
}

TEST(ExplorerController, ResetStateValidatesAndClearsUndo) {
  ExplorerController c(test_space(), nullptr);
  c.move({0, 1});
  ExplorerState s;
  s.current = vec3(0.1f, 0.2f, 0.3f);
  s.step = 0.2;
  c.resetState(s);
  EXPECT_EQ(c.undoStack()->count(), 0);
  EXPECT_TRUE(c.state() == s);
  s.current = Eigen::VectorXf::Zero(2);
  EXPECT_THROW(c.resetState(s), ValidationError);
}

}  // namespace
}  // namespace procspace::explorer
