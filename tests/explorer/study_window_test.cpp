// The participant windows end to end: a driver clicks through instructions, catalog, both tasks (Done,
// "satisfied?"), the questionnaire and the thank-you page, and the database holds the whole participant.
#include "procspace/explorer/study_window.hpp"

#include <gtest/gtest.h>

#include <QAbstractButton>
#include <QButtonGroup>
#include <QMessageBox>
#include <QPushButton>
#include <QRadioButton>
#include <QTimer>
#include <filesystem>

#include "common/random_bundle.hpp"
#include "procspace/study/study_db.hpp"
#include "qt_app.hpp"

namespace procspace::explorer {
namespace {

// Clicks (soon) the first visible, enabled button labelled `text` in any top-level window; true if found.
bool click(const QString& text) {
  for (QWidget* top : QApplication::topLevelWidgets()) {
    if (!top->isVisible()) continue;
    for (QAbstractButton* b : top->findChildren<QAbstractButton*>())
      if (b->isVisible() && b->isEnabled() && b->text().remove('&') == text) {
        QTimer::singleShot(0, b, [b] { b->click(); });  // queued: a click may open a nested modal loop
        return true;
      }
  }
  return false;
}

// Answers every questionnaire row with its second radio button.
bool answer_questionnaire() {
  for (QWidget* top : QApplication::topLevelWidgets()) {
    if (!top->isVisible() || top->windowTitle() != "Questionnaire") continue;
    for (QButtonGroup* g : top->findChildren<QButtonGroup*>())
      if (g->checkedId() < 0) g->button(2)->click();
    return true;
  }
  return false;
}

TEST(StudyWindow, AParticipantClicksThroughTheWholeStudy) {
  const char* display = std::getenv("DISPLAY");
  if (display == nullptr || *display == '\0')
    GTEST_SKIP() << "no X display (run under xvfb-run -a): the task windows need GL";
  testing::qt_app();
  const std::string dir = std::string(PROCSPACE_BINARY_DIR) + "/test_out/explorer_study_window";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir + "/bundle");
  study::Study s = study::default_study("containers");
  s.bundle = procspace::testing::write_test_bundle(dir + "/bundle");
  s.catalog_count = 4;
  s.questionnaire.items.resize(2);
  study::write_study(s, dir + "/study.json");

  // Each tick presses what the participant would press next; the order follows the flow.
  const QStringList script = {"Start", "Continue", "Begin",  "Done", "Begin",
                              "Done",  "Yes",      "Submit", "Close"};
  int next = 0;
  QTimer driver;
  QObject::connect(&driver, &QTimer::timeout, [&] {
    for (QWidget* top : QApplication::topLevelWidgets())
      if (auto* box = qobject_cast<QMessageBox*>(top);
          box && box->isVisible() && box->icon() == QMessageBox::Critical)
        ADD_FAILURE() << box->text().toStdString(), box->reject();
    if (next >= script.size()) return;
    if (script[next] == "Submit") answer_questionnaire();
    if (click(script[next])) ++next;
  });
  driver.start(150);
  const int rc = run_study(
      {QString::fromStdString(dir + "/study.json"), "", QString::fromStdString(dir + "/study.sqlite")});
  driver.stop();
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(next, script.size());

  const study::StudyDb db(dir + "/study.sqlite");
  const auto participants = db.participants();
  ASSERT_EQ(participants.size(), 1u);
  EXPECT_GE(participants[0].finished_ms, 0);
  const auto tasks = db.tasks();
  ASSERT_EQ(tasks.size(), 2u);
  for (const study::TaskRow& t : tasks) {
    EXPECT_GE(t.ended_ms, t.started_ms);
    EXPECT_EQ(t.final_params.size(), model("containers").spec().size());
  }
  EXPECT_EQ(tasks[0].interface, study::Interface::kSliders);  // the first participant is in group A
  EXPECT_EQ(tasks[1].satisfied, 1);
  EXPECT_EQ(db.answers().size(), 4u);  // 2 items x 2 interfaces, all "2"
  for (const study::Answer& a : db.answers()) EXPECT_EQ(a.value, 2);
  int task_events = 0;
  for (const study::Event& e : db.events()) task_events += e.participant_id == participants[0].id;
  EXPECT_GE(task_events, 5);  // start/done of both tasks and the questionnaire, plus the explorer's own
}

}  // namespace
}  // namespace procspace::explorer
