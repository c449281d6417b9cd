#include "progress.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <csignal>

#include "procspace/sampling/sampler.hpp"

namespace procspace::cli {
namespace {

std::atomic<bool> g_cancel{false};
std::atomic<bool> g_whole_lines{false};

extern "C" void on_sigint(int) {
  g_cancel.store(true);
}

constexpr double kTerminalInterval = 0.1;  // s between redraws of a terminal line
constexpr double kLogInterval = 2.0;       // s between progress lines in a file or a pipe

}  // namespace

CancelScope::CancelScope() : previous_(std::signal(SIGINT, on_sigint)) {
  g_cancel.store(false);
}

CancelScope::~CancelScope() {
  std::signal(SIGINT, previous_);
}

const std::atomic<bool>& cancel_flag() {
  return g_cancel;
}

void check_cancel(const std::string& what) {
  if (g_cancel.load())
    throw CancelledError(fmt::format("{} cancelled (Ctrl-C); its output was not written", what));
}

void set_whole_progress_lines(bool whole) {
  g_whole_lines.store(whole);
}

Progress::Progress(std::FILE* out)
    : Progress(out, !g_whole_lines.load() && isatty(fileno(out)) != 0,
               !g_whole_lines.load() && isatty(fileno(out)) != 0 ? kTerminalInterval : kLogInterval) {}

Progress::Progress(std::FILE* out, bool terminal, double interval_s)
    : out_(out), terminal_(terminal), interval_(interval_s) {}

Progress::~Progress() {
  if (width_ > 0) fmt::print(out_, "\n");
}

void Progress::update(const std::string& text) {
  const auto now = std::chrono::steady_clock::now();
  if (shown_any_ && now - last_shown_ < interval_) {
    pending_ = text;
    return;
  }
  show(text);
  last_shown_ = now;
}

void Progress::finish(const std::string& text) {
  show(text);
  if (terminal_) fmt::print(out_, "\n");
  std::fflush(out_);
  width_ = 0;
  shown_any_ = false;
}

void Progress::finish() {
  if (!pending_.empty()) return finish(std::string(pending_));  // a copy: show() clears pending_
  if (width_ > 0) fmt::print(out_, "\n");
  width_ = 0;
  shown_any_ = false;
}

void Progress::show(const std::string& text) {
  pending_.clear();
  shown_any_ = true;
  if (!terminal_) {
    fmt::print(out_, "{}\n", text);
    std::fflush(out_);
    return;
  }
  // Blanks over what is left of a longer previous line.
  fmt::print(out_, "\r{}{}", text, std::string(width_ > text.size() ? width_ - text.size() : 0, ' '));
  std::fflush(out_);
  width_ = text.size();
}

}  // namespace procspace::cli
