// Runs the real procspace-explorer under the test's display (ctest runs inside xvfb-run) with --screenshot
// and checks that the central view shows a rendered, coloured model.
#include <gtest/gtest.h>

#include <QImage>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "common/random_bundle.hpp"

namespace procspace::explorer {
namespace {

const std::string kExe = std::string(PROCSPACE_BINARY_DIR) + "/bin/procspace-explorer";

std::string out_dir() {
  const std::string dir = std::string(PROCSPACE_BINARY_DIR) + "/test_out/explorer_screenshot";
  std::filesystem::create_directories(dir);
  return dir;
}

int run(const std::string& args) {
  const int status = std::system((kExe + " " + args).c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

void require_display() {
  const char* display = std::getenv("DISPLAY");
  if (display == nullptr || *display == '\0') GTEST_SKIP() << "no X display (run under xvfb-run -a)";
  if (!std::filesystem::exists(kExe)) GTEST_SKIP() << kExe << " is not built";
}

// Pixels with a clear hue: the part colours of a rendered model, not the grey UI or background.
double coloured_fraction(const QImage& image, const QRect& region) {
  int coloured = 0;
  for (int y = region.top(); y <= region.bottom(); ++y)
    for (int x = region.left(); x <= region.right(); ++x) {
      const QColor c = image.pixelColor(x, y);
      if (std::abs(c.red() - c.green()) + std::abs(c.green() - c.blue()) + std::abs(c.red() - c.blue()) > 40)
        ++coloured;
    }
  return double(coloured) / double(region.width() * region.height());
}

TEST(ExplorerScreenshot, WindowShowsARenderedModel) {
  require_display();
  const std::string dir = out_dir();
  const std::string bundle = procspace::testing::write_test_bundle(dir + "/bundle");
  const std::string png = dir + "/window.png";
  std::filesystem::remove(png);
  ASSERT_EQ(run(bundle + " --screenshot " + png + " --size 1200x800 --log " + dir +
                "/log.sqlite --landmarks " + dir + "/landmarks.sqlite"),
            0);
  QImage image(QString::fromStdString(png));
  ASSERT_FALSE(image.isNull()) << "no PNG at " << png;
  EXPECT_GE(image.width(), 1200);  // the window may grow to its layout's minimum size
  EXPECT_GE(image.height(), 800);
  // The central view sits in the middle of the left three quarters of the window.
  const QRect centre(int(0.30 * 1200), int(0.35 * 800), int(0.15 * 1200), int(0.30 * 800));
  EXPECT_GT(coloured_fraction(image, centre), 0.05)
      << "the central view shows no coloured model; see " << png;
}

// The design map tab: icons of the seeded presets rendered on the map, and the GL view beside it.
TEST(ExplorerScreenshot, MapTabShowsIconsAndAModel) {
  require_display();
  const std::string dir = out_dir() + "/map";
  std::filesystem::create_directories(dir);
  const std::string bundle = procspace::testing::write_test_bundle(dir + "/bundle");
  const std::string png = dir + "/map.png";
  std::filesystem::remove(png);
  std::filesystem::remove(dir + "/landmarks.sqlite");
  ASSERT_EQ(run(bundle + " --no-log --tab map --landmarks " + dir + "/landmarks.sqlite --screenshot " + png +
                " --size 1200x800"),
            0);
  QImage image(QString::fromStdString(png));
  ASSERT_FALSE(image.isNull()) << "no PNG at " << png;
  // The map takes the left ~60% of the window, the model view the upper right.
  const QRect map(10, 80, int(0.55 * 1200), 600);
  const QRect view(int(0.70 * 1200), int(0.15 * 800), int(0.2 * 1200), int(0.35 * 800));
  EXPECT_GT(coloured_fraction(image, map), 0.01) << "no icon thumbnails on the map; see " << png;
  EXPECT_GT(coloured_fraction(image, view), 0.05) << "the map's model view is empty; see " << png;
}

TEST(ExplorerScreenshot, DamagedBundleFailsWithAMessage) {
  require_display();
  const std::string dir = out_dir() + "/damaged";
  procspace::testing::write_test_bundle(dir);
  std::filesystem::resize_file(dir + "/weights.bin", 10);
  const std::string err = out_dir() + "/damaged.txt";
  EXPECT_EQ(run(dir + " --no-log --landmarks " + out_dir() + "/landmarks.sqlite --screenshot " + out_dir() +
                "/damaged.png 2> " + err),
            2);
  std::ifstream in(err);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("Cannot open the bundle"), std::string::npos) << text;
}

}  // namespace
}  // namespace procspace::explorer
