// The explorer application: command line parsing and the main loop (explorer/main.cpp only calls this).
#pragma once
#include <QString>

namespace procspace::explorer {

// procspace-explorer [BUNDLE] [--session-file FILE] [--log FILE | --no-log] [--landmarks FILE]
// [--tab navigation|sliders|map] [--screenshot FILE.png [--size WxH]] [--bench]
// procspace-explorer --study STUDY.json [--participant ID] [--study-db FILE]  (docs/STUDY.md)
// Returns the process exit code.
int run_explorer(int argc, char** argv);

// Prints "procspace-explorer: TEXT" on stderr as one line (line breaks become spaces; docs/RELIABILITY.md).
void printError(const QString& text);

}  // namespace procspace::explorer
