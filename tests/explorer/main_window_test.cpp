// The window's study API: study mode shows one interface and hides every way to another one or to the
// model switch; currentParams() and modelChanged() follow the shown interface.
#include "procspace/explorer/main_window.hpp"

#include <gtest/gtest.h>

#include <QAction>
#include <QComboBox>
#include <QTabBar>
#include <QTabWidget>
#include <filesystem>

#include "common/random_bundle.hpp"
#include "qt_app.hpp"

namespace procspace::explorer {
namespace {

std::string bundle_dir() {
  static const std::string dir = [] {
    const std::string d = std::string(PROCSPACE_BINARY_DIR) + "/test_out/explorer_main_window/bundle";
    std::filesystem::create_directories(d);
    return procspace::testing::write_test_bundle(d);
  }();
  return dir;
}

WindowOptions test_options() {
  WindowOptions o;  // no interaction log; the landmark store under test_out, not the user's
  o.landmarksPath = QString::fromStdString(std::string(PROCSPACE_BINARY_DIR) +
                                           "/test_out/explorer_main_window/landmarks.sqlite");
  return o;
}

QAction* action(MainWindow& window, const QString& text) {
  for (QAction* a : window.findChildren<QAction*>())
    if (a->text() == text) return a;
  return nullptr;
}

TEST(MainWindowStudy, StudyModeShowsOnlyTheChosenInterface) {
  testing::qt_app();
  for (study::Interface only :
       {study::Interface::kNavigation, study::Interface::kSliders, study::Interface::kMap}) {
    MainWindow window(test_options());
    ASSERT_TRUE(window.openBundle(QString::fromStdString(bundle_dir()), true).isEmpty());
    window.setStudyMode(only);
    EXPECT_TRUE(window.inStudyMode());
    EXPECT_EQ(window.currentInterface(), only);
    auto* tabs = window.findChild<QTabWidget*>();
    ASSERT_NE(tabs, nullptr);
    EXPECT_TRUE(tabs->tabBar()->isHidden());
    int enabled = 0;
    for (int i = 0; i < tabs->count(); ++i) enabled += tabs->isTabEnabled(i) ? 1 : 0;
    EXPECT_EQ(enabled, 1) << "other interfaces stay reachable";
    for (const char* text : {"Open &bundle...", "Open &session...", "&Randomize", "&Recent files",
                             "&Export mesh...", "Export &params JSON..."}) {
      QAction* a = action(window, text);
      ASSERT_NE(a, nullptr) << text;
      EXPECT_FALSE(a->isVisible()) << text;
      EXPECT_FALSE(a->isEnabled()) << text;
    }
    QAction* undo = nullptr;
    for (QAction* a : window.findChildren<QAction*>())
      if (a->text().startsWith("&Undo")) undo = a;
    ASSERT_NE(undo, nullptr);
    EXPECT_TRUE(undo->isVisible());
    // Switching tabs programmatically to another interface is refused by the disabled tabs.
    tabs->setCurrentIndex((tabs->currentIndex() + 1) % tabs->count());
    EXPECT_EQ(window.currentInterface(), only);
  }
}

TEST(MainWindowStudy, CurrentParamsFollowTheModelAndSignalChanges) {
  testing::qt_app();
  MainWindow window(test_options());
  EXPECT_THROW(window.currentParams(), Error);
  int changed = 0;
  QObject::connect(&window, &MainWindow::modelChanged, [&] { ++changed; });
  ASSERT_TRUE(window.openBundle(QString::fromStdString(bundle_dir()), true).isEmpty());
  EXPECT_GE(changed, 1) << "opening a bundle changes the model";
  ExplorerController* c = window.controller();
  EXPECT_EQ(window.currentParams(), c->space().decode(c->state().current));

  const int before = int(changed);
  c->move({0, 1});
  EXPECT_EQ(changed, before + 1);
  EXPECT_EQ(window.currentParams(), c->space().decode(c->state().current));
  c->undoStack()->undo();
  EXPECT_EQ(changed, before + 2);

  window.setStudyMode(study::Interface::kSliders);
  std::vector<double> unit = c->state().sliders;
  ASSERT_EQ(unit.size(), c->space().spec().size());
  unit[0] = unit[0] > 0.5 ? 0.1 : 0.9;
  const int beforeSliders = int(changed);
  c->setSliders(unit, c->beginGesture());
  EXPECT_EQ(changed, beforeSliders + 1);
  EXPECT_EQ(window.currentParams(), c->space().spec().denormalize(unit));
}

TEST(MainWindowPresets, TheListHoldsThePresetsAndChoosingOneJumpsThere) {
  testing::qt_app();
  MainWindow window(test_options());
  ASSERT_TRUE(window.openBundle(QString::fromStdString(bundle_dir()), true).isEmpty());
  auto* presets = window.findChild<QComboBox*>("presets");
  ASSERT_NE(presets, nullptr);
  ExplorerController* c = window.controller();
  const auto& list = c->space().model().presets();
  ASSERT_EQ(presets->count(), int(list.size()) + 1);  // after the "Jump to a preset..." prompt
  for (size_t i = 0; i < list.size(); ++i)
    EXPECT_EQ(presets->itemText(int(i) + 1).toStdString(), list[i].name);
  const QString name = QString::fromStdString(list.back().name);
  ASSERT_TRUE(window.choosePreset(name).isEmpty());
  EXPECT_EQ(presets->currentText(), name);
  EXPECT_EQ(c->state().current, c->space().encode_shape(c->space().model().preset(list.back().name)));
  EXPECT_FALSE(window.choosePreset("no such preset").isEmpty());
  window.setStudyMode(study::Interface::kNavigation);
  EXPECT_FALSE(presets->isVisibleTo(&window)) << "a study task must not offer the presets";
}

}  // namespace
}  // namespace procspace::explorer
