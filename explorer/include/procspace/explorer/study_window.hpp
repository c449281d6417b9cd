// `procspace-explorer --study STUDY.json [--participant ID]`: the participant's windows around StudyFlow
// (instructions, catalog grid, one MainWindow per task in study mode with a Done panel, questionnaire).
#pragma once
#include <QString>

namespace procspace::explorer {

struct StudyRunOptions {
  QString studyPath;    // the study file
  QString participant;  // empty: a new anonymous participant; else resume this one
  QString dbPath;       // the study database (also the interaction log); empty: STUDY.sqlite beside the file
};

// Runs the flow in the running QApplication; returns the exit code (0 finished, 1 left before the end,
// resumable with --participant; 2 the study, database or bundle is unusable: one line on stderr, and a
// dialog too once the flow's pages have shown).
int run_study(const StudyRunOptions& options);

}  // namespace procspace::explorer
