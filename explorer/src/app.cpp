#include "procspace/explorer/app.hpp"

#include <QApplication>
#include <QCommandLineParser>
#include <QDir>
#include <QElapsedTimer>
#include <QFileInfo>
#include <QRegularExpression>
#include <QStandardPaths>
#include <QTimer>
#include <algorithm>
#include <cstdio>
#include <optional>

#include "procspace/explorer/main_window.hpp"
#include "procspace/explorer/mesh_view.hpp"
#include "procspace/explorer/study_window.hpp"
#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/output_check.hpp"
#include "procspace/models/procedural_model.hpp"

namespace procspace::explorer {
namespace {

// Polls until the window is idle (main view current, thumbnails done) three times in a row, then calls
// done(true); done(false) after timeoutMs or as soon as the model view reports that it cannot draw (no GL).
void whenIdle(MainWindow* window, int timeoutMs, std::function<void(bool)> done) {
  auto* timer = new QTimer(window);
  auto* clock = new QElapsedTimer;
  clock->start();
  auto streak = std::make_shared<int>(0);
  QObject::connect(timer, &QTimer::timeout, window, [=] {
    *streak = window->isIdle() ? *streak + 1 : 0;
    const bool timedOut = clock->elapsed() > timeoutMs;
    const bool noGl = !window->glProblem().isEmpty();  // the model view can never draw
    if (*streak >= 3 || timedOut || noGl) {
      timer->stop();
      timer->deleteLater();
      delete clock;
      done(!timedOut && !noGl);
    }
  });
  timer->start(50);
}

// --size WxH, each side in [kMinSide, kMaxSide] (larger windows abort in xcb); nullopt otherwise.
constexpr int kMinSide = 64, kMaxSide = 8192;
std::optional<QSize> parseSize(const QString& text) {
  const QRegularExpressionMatch m = QRegularExpression("^(\\d{1,5})x(\\d{1,5})$").match(text);
  if (!m.hasMatch()) return std::nullopt;
  const QSize size(m.captured(1).toInt(), m.captured(2).toInt());
  if (std::min(size.width(), size.height()) < kMinSide || std::max(size.width(), size.height()) > kMaxSide)
    return std::nullopt;
  return size;
}

int runExplorer(QApplication& app);

}  // namespace

void printError(const QString& text) {
  QString line = text.simplified();  // line breaks and runs of spaces become one space
  std::fprintf(stderr, "procspace-explorer: %s\n", qPrintable(line));
}

int run_explorer(int argc, char** argv) {
  QApplication app(argc, argv);
  // Startup errors that escape a slot or a constructor end the program with one line, never "terminate".
  try {
    return runExplorer(app);
  } catch (const std::exception& e) {
    printError(QString::fromStdString(e.what()));
    return 2;
  }
}

namespace {

int runExplorer(QApplication& app) {
  QApplication::setApplicationName("procspace-explorer");
  QApplication::setOrganizationName("ProcSpace");

  QCommandLineParser parser;
  parser.setApplicationDescription(
      "Navigate the latent space of a procedural model (Yumer et al. 2015): arrows, thumbnails, "
      "interpolation between saved models, and the conventional sliders.");
  const QCommandLineOption help = parser.addHelpOption();
  parser.addPositionalArgument("bundle", "trained bundle folder (default: the shipped Containers bundle)",
                               "[BUNDLE]");
  // Not "--session": QGuiApplication takes -session for X session management.
  QCommandLineOption session("session-file", "open an exploration session file", "FILE");
  QCommandLineOption log("log", "interaction log (SQLite) to append to", "FILE");
  QCommandLineOption noLog("no-log", "do not write an interaction log");
  QCommandLineOption screenshot("screenshot", "render the window after loading to FILE.png and exit",
                                "FILE.png");
  QCommandLineOption size("size", "window size for --screenshot / --bench (default 1600x1000)", "WxH",
                          "1600x1000");
  QCommandLineOption bench("bench", "print latency figures measured in the running window and exit");
  QCommandLineOption studyFile("study", "run a user study's participant flow (docs/STUDY.md)", "STUDY.json");
  QCommandLineOption participant("participant", "with --study: resume this participant", "ID");
  QCommandLineOption studyDb("study-db",
                             "with --study: the study database, a file or a postgresql:// URI (default "
                             "STUDY.sqlite)",
                             "FILE|URI");
  parser.addOptions({session, log, noLog, screenshot, size, bench});
  parser.addOptions({studyFile, participant, studyDb});
  QCommandLineOption landmarks("landmarks",
                               "the design map's landmark store, an SQLite file or a postgresql:// URI "
                               "(seeded from the model's presets; default: the app data folder's "
                               "landmarks.sqlite)",
                               "FILE|URI");
  QCommandLineOption tab("tab", "open on this interface: navigation, sliders or map", "NAME", "navigation");
  QCommandLineOption preset(
      "preset", "start at this preset's encoded latent point (default: the model's first preset)", "NAME");
  QCommandLineOption modelFile("model-file",
                               "register an external model (MODEL.procspace.json, docs/FORMATS.md) whose "
                               "bundle is opened",
                               "FILE");
  QCommandLineOption noPrefetch("no-prefetch",
                                "do not make the shapes two steps ahead along every arrow in the background");
  parser.addOptions({landmarks, tab, preset, modelFile, noPrefetch});
  // parse(), not process(): its errors are one line and exit code 2, like the procspace CLI's.
  if (!parser.parse(QApplication::arguments())) {
    printError(parser.errorText() + " (see --help)");
    return 2;
  }
  if (parser.isSet(help)) parser.showHelp(0);
  if (parser.isSet(modelFile)) {
    try {
      register_model_file(parser.value(modelFile).toStdString());
    } catch (const Error& e) {
      printError(QString::fromStdString(e.what()));
      return 2;
    }
  }
  if (parser.isSet(studyFile))
    return run_study({parser.value(studyFile), parser.value(participant), parser.value(studyDb)});

  WindowOptions options;
  options.prefetch = !parser.isSet(noPrefetch);
  if (!parser.isSet(noLog))
    options.logPath = parser.isSet(log) ? parser.value(log)
                                        : QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) +
                                              "/interactions.sqlite";
  const std::optional<QSize> windowSize = parseSize(parser.value(size));
  if (!windowSize) {
    printError(QString("--size must be WxH with each side in [%1, %2], e.g. 1600x1000, got '%3'")
                   .arg(kMinSide)
                   .arg(kMaxSide)
                   .arg(parser.value(size)));
    return 2;
  }
  options.landmarksPath = parser.value(landmarks);
  const std::optional<study::Interface> shownInterface =
      study::parse_interface(parser.value(tab).toStdString());
  if (!shownInterface) {
    printError(QString("--tab must be navigation, sliders or map, got '%1'").arg(parser.value(tab)));
    return 2;
  }
  const bool batch = parser.isSet(screenshot) || parser.isSet(bench);
  const QStringList positional = parser.positionalArguments();
  const QString bundle = positional.isEmpty() ? QString(PROCSPACE_DEFAULT_BUNDLE) : positional.first();
  if (parser.isSet(screenshot)) {
    // Before any window: the screenshot must not replace an input (docs/RELIABILITY.md).
    const auto use = [](const char* option, const QString& path) {
      return PathUse{option, path.toStdString()};
    };
    check_outputs({use("bundle", parser.isSet(session) ? QString() : bundle),
                   use("--session-file", parser.value(session)), use("--log", options.logPath),
                   use("--landmarks", parser.value(landmarks))},
                  {{"--screenshot", parser.value(screenshot).toStdString(), OutputKind::kFile, {".png"}}});
  }

  MainWindow window(options);
  window.resize(*windowSize);
  window.show();
  QString error;
  if (parser.isSet(session))
    error = window.openSession(parser.value(session), batch);
  else
    error = window.openBundle(bundle, batch);
  if (batch && !error.isEmpty()) return 2;
  // A bundle opens on a design, the model's first preset, not on the average shape at the box centre.
  const QStringList presets = parser.isSet(session) ? QStringList() : window.presetNames();
  const QString start = parser.isSet(preset) ? parser.value(preset) : presets.value(0);
  if (!start.isEmpty() && error.isEmpty()) {
    const QString presetError = window.choosePreset(start);
    if (!presetError.isEmpty()) {
      printError("--preset: " + presetError);
      if (batch) return 2;
    }
  }
  window.showInterface(*shownInterface);

  if (parser.isSet(bench)) {
    int rc = 0;
    QTimer::singleShot(0, &window, [&] {
      rc = window.runBench();
      app.exit(rc);
    });
    return app.exec();
  }
  if (parser.isSet(screenshot)) {
    const QString path = parser.value(screenshot);
    whenIdle(&window, 120000, [&, path](bool idle) {
      if (!idle) {
        const QString gl = window.glProblem();
        if (gl.isEmpty())
          printError("the window did not finish rendering within 120 s");
        else
          printError("cannot take the screenshot: " + gl);
        app.exit(gl.isEmpty() ? 3 : 4);
        return;
      }
      QApplication::processEvents();
      const QPixmap pixmap = grabWithGlViews(&window);  // the GL views are native windows grab() misses
      try {  // written to a temporary name, then renamed into place
        write_atomically(path.toStdString(), [&](const std::string& tmp) {
          if (!pixmap.save(QString::fromStdString(tmp), "PNG"))
            throw IoError("cannot write the screenshot " + path.toStdString() +
                          " (Qt could not write the PNG)");
        });
      } catch (const Error& e) {
        printError(QString::fromStdString(e.what()));
        app.exit(2);
        return;
      }
      std::printf("screenshot: %s (%dx%d)\n", qPrintable(path), pixmap.width(), pixmap.height());
      app.exit(0);
    });
    return app.exec();
  }
  return app.exec();
}

}  // namespace

}  // namespace procspace::explorer
