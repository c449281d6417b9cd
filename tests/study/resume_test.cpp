#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <tuple>

#include "procspace/models/error.hpp"
#include "study_test_util.hpp"

namespace procspace::study {
namespace {

using testing::event_keys;
using testing::fast_options;
using testing::fresh_db;
using testing::shipped_bundle;
using testing::small_study;

constexpr size_t kParticipants = 3;

std::vector<std::tuple<std::string, int, int64_t, int>> task_keys(const StudyDb& db) {
  std::vector<std::tuple<std::string, int, int64_t, int>> out;
  for (const TaskRow& t : db.tasks())
    out.emplace_back(t.participant_id, t.task_index, t.ended_ms - t.started_ms, t.satisfied);
  return out;
}

class Resume : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    reference_path_ = fresh_db("resume_reference.sqlite");
    StudyDb db(reference_path_);
    simulate_study(db, small_study(), shipped_bundle(), kParticipants, fast_options());
  }
  static std::string reference_path_;
};
std::string Resume::reference_path_;

TEST_F(Resume, SigkillMidRunThenResumeGivesTheSameEventsOnce) {
  const StudyDb reference(reference_path_);
  const std::vector<testing::EventKey> expected = event_keys(reference);
  ASSERT_GT(expected.size(), 100u);
  const int64_t kill_at = int64_t(expected.size() / 2);  // in the second participant's tasks

  const std::string path = fresh_db("resume_killed.sqlite");
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // the child writes until it is killed: no destructor, no rollback, no flush
    StudyDb db(path);
    SimulationOptions options = fast_options();
    options.on_event = [kill_at](int64_t written) {
      if (written == kill_at) raise(SIGKILL);
    };
    simulate_study(db, small_study(), shipped_bundle(), kParticipants, options);
    _exit(0);  // not reached
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(WTERMSIG(status), SIGKILL);

  StudyDb db(path);
  EXPECT_EQ(int64_t(db.events().size()), kill_at);  // every committed event survived the kill
  size_t unfinished = 0;
  const size_t existing = db.participants().size();
  for (const ParticipantRow& p : db.participants()) unfinished += p.finished_ms < 0;
  EXPECT_EQ(unfinished, 1u);

  const SimulationSummary summary =
      simulate_study(db, small_study(), shipped_bundle(), kParticipants, fast_options());
  EXPECT_EQ(summary.participants_resumed, 1u);
  EXPECT_EQ(summary.participants_added, kParticipants - existing);
  EXPECT_GT(summary.events_already_there, 0);
  EXPECT_EQ(event_keys(db), expected);  // none missing, none twice
  EXPECT_EQ(task_keys(db), task_keys(reference));
  EXPECT_EQ(db.answers().size(), reference.answers().size());
  for (const ParticipantRow& p : db.participants()) EXPECT_GE(p.finished_ms, 0) << p.id;
}

TEST_F(Resume, InterruptedWriterResumesInProcess) {
  const StudyDb reference(reference_path_);
  const std::string path = fresh_db("resume_interrupted.sqlite");
  {
    StudyDb db(path);
    SimulationOptions options = fast_options();
    options.on_event = [](int64_t written) {
      if (written == 37) throw Error("interrupted");
    };
    EXPECT_THROW(simulate_study(db, small_study(), shipped_bundle(), kParticipants, options), Error);
    EXPECT_EQ(db.events().size(), 37u);
  }
  StudyDb db(path);
  simulate_study(db, small_study(), shipped_bundle(), kParticipants, fast_options());
  EXPECT_EQ(event_keys(db), event_keys(reference));
  // A second run over a complete DB writes nothing.
  const SimulationSummary again =
      simulate_study(db, small_study(), shipped_bundle(), kParticipants, fast_options());
  EXPECT_EQ(again.events_written, 0);
  EXPECT_EQ(again.participants_added + again.participants_resumed, 0u);
}

TEST_F(Resume, ADifferentStudyIsRefused) {
  StudyDb db(reference_path_);
  Study other = small_study();
  other.name = "another";
  EXPECT_THROW(simulate_study(db, other, shipped_bundle(), kParticipants, fast_options()), ValidationError);
}

TEST_F(Resume, ResumeTaskPointsAtTheFirstUnfinishedTask) {
  const std::string path = fresh_db("resume_point.sqlite");
  StudyDb db(path);
  const Study s = small_study();
  db.bind(s);
  db.add_participant({"p1", 0, "A", false, 0, 1, -1});
  EXPECT_EQ(resume_task(s, db, "p1"), 0u);
  TaskRow t;
  t.participant_id = "p1";
  t.label = "#1";
  t.started_ms = 10;
  db.start_task(t);
  EXPECT_EQ(resume_task(s, db, "p1"), 0u);
  db.end_task("p1", 0, 70, {0.5}, {}, -1, false);
  EXPECT_EQ(resume_task(s, db, "p1"), 1u);
  t.started_ms = 999;  // a resumed start keeps the first one
  db.start_task(t);
  EXPECT_EQ(db.task("p1", 0)->started_ms, 10);
  EXPECT_THROW(db.end_task("p1", 0, 80, {0.5}, {}, -1, false), ValidationError);  // ended once only
}

}  // namespace
}  // namespace procspace::study
