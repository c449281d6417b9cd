// Ctrl-C and progress lines, one way for every command: a CancelScope per long command, a Progress per task.
#pragma once
#include <atomic>
#include <chrono>
#include <cstdio>
#include <functional>
#include <string>

namespace procspace::cli {

// Installs a SIGINT handler for its lifetime that sets cancel_flag() (cleared on entry); long commands check
// it between steps. Every output is written atomically, so a cancelled command leaves no half-written file.
class CancelScope {
 public:
  CancelScope();
  ~CancelScope();
  CancelScope(const CancelScope&) = delete;
  CancelScope& operator=(const CancelScope&) = delete;

 private:
  void (*previous_)(int);
};

// Set by Ctrl-C inside a CancelScope.
const std::atomic<bool>& cancel_flag();
// Throws CancelledError "WHAT cancelled (Ctrl-C); its output was not written" once Ctrl-C was pressed.
void check_cancel(const std::string& what);

// One progress line. On a terminal an update redraws the line in place (at most every 0.1 s); elsewhere (a
// file, a pipe), and on a terminal while whole_progress_lines is set, updates are whole lines, at most one
// per `interval_s`. finish() always shows its text and
// ends the line; the next update starts a new one. Not thread safe: callers serialize updates.
class Progress {
 public:
  explicit Progress(std::FILE* out = stderr);
  Progress(std::FILE* out, bool terminal, double interval_s);
  ~Progress();  // ends a line a terminal was left on
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void update(const std::string& text);  // may be skipped (rate limit)
  void finish(const std::string& text);
  void finish();  // the last update's text, if it was skipped; ends the line

 private:
  void show(const std::string& text);
  std::FILE* out_;
  bool terminal_;
  std::chrono::duration<double> interval_;
  std::chrono::steady_clock::time_point last_shown_{};
  bool shown_any_ = false;  // since the last finish
  std::string pending_;     // the last update not shown
  size_t width_ = 0;        // of the line a terminal shows now (0: none open)
};

// While set, Progress(out) writes whole lines on a terminal too: for the pipeline, whose stages run at once
// and print from several threads (a line redrawn in place would take the others' lines into it).
void set_whole_progress_lines(bool whole);

// What a long step of `procspace pipeline` tells the run's ETA: its share done, and the note its progress
// lines end with ("; pipeline ETA hh:mm:ss"). Empty (the commands on their own): no note.
struct StageProgress {
  std::function<void(double)> fraction = {};  // of the step done, 0..1
  std::function<std::string()> note = {};     // e.g. "pipeline ETA 00:03:10", "" while not known
  std::string label = {};  // what its progress lines start with, where stages run at once ("bundle")
  std::string prefix() const { return label.empty() ? label : label + ": "; }
  void operator()(double f) const {
    if (fraction) fraction(f);
  }
  std::string suffix() const {
    const std::string text = note ? note() : std::string();
    return text.empty() ? text : "; " + text;
  }
};

}  // namespace procspace::cli
