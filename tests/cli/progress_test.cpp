// The one progress line every command uses: redrawn in place on a terminal, whole lines elsewhere.
#include "progress.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <cstdio>
#include <string>

#include "procspace/sampling/sampler.hpp"

namespace procspace::cli {
namespace {

// Everything written to a temporary FILE.
class Captured {
 public:
  Captured() : file_(std::tmpfile()) {}
  ~Captured() { std::fclose(file_); }
  std::FILE* file() { return file_; }
  std::string text() {
    std::fflush(file_);
    std::string out(static_cast<size_t>(std::ftell(file_)), '\0');
    std::rewind(file_);
    out.resize(std::fread(out.data(), 1, out.size(), file_));
    return out;
  }

 private:
  std::FILE* file_;
};

TEST(Progress, OffATerminalUpdatesAreWholeLinesAtAModestRate) {
  Captured out;
  {
    Progress line(out.file(), false, 3600.0);  // at most one line an hour
    for (int i = 1; i < 100; ++i) line.update("step " + std::to_string(i) + "/100");
    line.finish("step 100/100");
    line.update("next 1/2");
    line.update("next 2/2");  // within the hour: skipped...
    line.finish();            // ...and shown by finish()
  }
  EXPECT_EQ(out.text(), "step 1/100\nstep 100/100\nnext 1/2\nnext 2/2\n");
}

TEST(Progress, OffATerminalEveryUpdateShowsWithoutARateLimit) {
  Captured out;
  Progress line(out.file(), false, 0.0);
  line.update("a");
  line.update("b");
  line.finish();  // nothing skipped: nothing more to show
  EXPECT_EQ(out.text(), "a\nb\n");
  EXPECT_EQ(out.text().find('\r'), std::string::npos);
}

TEST(Progress, OnATerminalOneLineIsRedrawnAndEnded) {
  Captured out;
  {
    Progress line(out.file(), true, 0.0);
    line.update("rendering 10/10");
    line.update("done 9");  // shorter: blanks cover the rest of the longer line
    line.finish("ok");
    line.update("again");  // left open: the destructor ends it
  }
  EXPECT_EQ(out.text(), "\rrendering 10/10\rdone 9         \rok    \n\ragain\n");
}

TEST(CancelScope, ClearsTheFlagAndCheckCancelThrowsOnceSet) {
  const CancelScope scope;
  EXPECT_FALSE(cancel_flag().load());
  EXPECT_NO_THROW(check_cancel("training"));
  std::raise(SIGINT);  // the scope's handler sets the flag instead of ending the process
  EXPECT_TRUE(cancel_flag().load());
  try {
    check_cancel("training");
    ADD_FAILURE() << "no CancelledError after Ctrl-C";
  } catch (const CancelledError& e) {
    EXPECT_STREQ(e.what(), "training cancelled (Ctrl-C); its output was not written");
  }
}

}  // namespace
}  // namespace procspace::cli
