// procspace-explorer [BUNDLE] [--session-file FILE] [--screenshot FILE.png [--size WxH]] [--bench]
#include "procspace/explorer/app.hpp"

int main(int argc, char** argv) {
  return procspace::explorer::run_explorer(argc, argv);
}
