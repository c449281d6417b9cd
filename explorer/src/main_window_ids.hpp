// What the MainWindow's source files share (main_window.cpp, main_window_layout.cpp,
// main_window_thumbnails.cpp, latency_bench.cpp): render job ids, the tabs and the six arrows.
#pragma once
#include <Eigen/Core>
#include <QString>

#include "procspace/train/latent_navigator.hpp"

namespace procspace::explorer::main_window_ids {

inline constexpr int kMainId = 1;
inline constexpr int kSliderId = 2;
inline constexpr int kMapId = 3;
inline constexpr int kArrowIdBase = 100;  // + 2 * tile + (0 next, 1 last)
inline constexpr int kSavedIdBase = 1000;
inline constexpr int kMapIconIdBase = 100000;
enum Tab { kLatentTab = 0, kSlidersTab = 1, kMapTab = 2 };

inline constexpr train::Move kMoves[] = {{0, -1}, {1, -1}, {2, -1}, {0, 1}, {1, 1}, {2, 1}};
// Two shortcuts per move: arrow/page keys and a letter pair per axis.
inline constexpr const char* kShortcuts[][2] = {{"Left", "A"},  {"Down", "S"}, {"PgDown", "Q"},
                                                {"Right", "D"}, {"Up", "W"},   {"PgUp", "E"}};

}  // namespace procspace::explorer::main_window_ids
