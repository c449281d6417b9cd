#include "procspace/explorer/study_window.hpp"

#include <QApplication>
#include <QButtonGroup>
#include <QDialog>
#include <QDialogButtonBox>
#include <QDockWidget>
#include <QFile>
#include <QFileInfo>
#include <QGridLayout>
#include <QLabel>
#include <QListWidget>
#include <QMessageBox>
#include <QPushButton>
#include <QRadioButton>
#include <QScrollArea>
#include <QTimer>
#include <QVBoxLayout>
#include <cstdio>
#include <memory>
#include <optional>

#include "procspace/explorer/app.hpp"
#include "procspace/explorer/main_window.hpp"
#include "procspace/explorer/render_worker.hpp"
#include "procspace/explorer/study_flow.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/output_check.hpp"
#include "procspace/storage/database.hpp"
#include "procspace/train/model_space.hpp"

namespace procspace::explorer {
namespace {

constexpr int kThumb = 128;

QLabel* wrapped(const QString& text) {
  auto* label = new QLabel(text);
  label->setWordWrap(true);
  return label;
}

// Shows text and one button; returns false when the participant closed the window instead.
bool message_page(const QString& title, const QString& text, const QString& button) {
  QDialog dialog;
  dialog.setWindowTitle(title);
  auto* layout = new QVBoxLayout(&dialog);
  layout->addWidget(wrapped(text));
  auto* ok = new QPushButton(button);
  QObject::connect(ok, &QPushButton::clicked, &dialog, &QDialog::accept);
  layout->addWidget(ok, 0, Qt::AlignRight);
  dialog.resize(640, 320);
  return dialog.exec() == QDialog::Accepted;
}

// The catalog (the paper showed 1,000 random models): a scrollable grid filled as thumbnails render.
bool catalog_page(const StudyFlow& flow, const std::shared_ptr<const train::ModelSpace>& space) {
  QDialog dialog;
  dialog.setWindowTitle("Catalog");
  auto* layout = new QVBoxLayout(&dialog);
  layout->addWidget(
      wrapped(QString("These are %1 models made with the applications you will use. Look through "
                      "them, then press Continue.")
                  .arg(flow.study().catalog_count)));
  auto* grid = new QListWidget;
  grid->setViewMode(QListView::IconMode);
  grid->setIconSize(QSize(kThumb, kThumb));
  grid->setResizeMode(QListView::Adjust);
  grid->setMovement(QListView::Static);
  grid->setUniformItemSizes(true);
  layout->addWidget(grid, 1);
  std::vector<RenderJob> jobs;
  const std::vector<Params> models = catalog_models(flow.study());
  for (size_t i = 0; i < models.size(); ++i) {
    auto* item = new QListWidgetItem(QString::number(i + 1));
    item->setSizeHint(QSize(kThumb + 8, kThumb + 24));
    grid->addItem(item);
    RenderJob job;
    job.id = int(i);
    job.raw = models[i];
    job.width = job.height = kThumb;
    jobs.push_back(job);
  }
  RenderThread thread(space, std::make_shared<MeshCache>(), "catalog");
  QObject::connect(thread.worker(), &RenderWorker::ready, grid, [grid](const RenderResult& r) {
    if (!r.image.isNull() && r.id < grid->count())
      grid->item(r.id)->setIcon(QIcon(QPixmap::fromImage(r.image)));
  });
  thread.worker()->submit(std::move(jobs));
  auto* next = new QPushButton("Continue");
  QObject::connect(next, &QPushButton::clicked, &dialog, &QDialog::accept);
  layout->addWidget(next, 0, Qt::AlignRight);
  dialog.resize(1100, 800);
  return dialog.exec() == QDialog::Accepted;
}

// One task: a MainWindow showing only the task's interface, and a panel with the instructions, the
// target (replicate), the time left and Done. Returns false when the participant closed the window.
bool task_page(StudyFlow& flow, const QString& db_path, const QString& bundle,
               const std::shared_ptr<const train::ModelSpace>& space) {
  WindowOptions options;
  options.logPath = db_path;
  // The design map's landmarks belong to the study (seeded from the presets), not to the user's explorer:
  // a file beside the study's, or the study's own PostgreSQL database.
  const QFileInfo db(db_path);
  options.landmarksPath = storage::is_postgres_uri(db_path.toStdString())
                              ? db_path
                              : db.absolutePath() + "/" + db.completeBaseName() + "-landmarks.sqlite";
  MainWindow window(options);
  const QString error = window.openBundle(bundle, true);
  if (!error.isEmpty()) throw Error(error.toStdString());
  const study::Interface interface = flow.task_interface();
  window.setStudyMode(interface);
  window.setWindowTitle(QString("Application %1").arg(QString::fromStdString(flow.task_label())));
  if (window.controller() && window.controller()->log())
    window.controller()->log()->set_study_context(flow.participant_id(), int(flow.task()));

  auto* dock =
      new QDockWidget(QString("Application %1").arg(QString::fromStdString(flow.task_label())), &window);
  dock->setFeatures(QDockWidget::NoDockWidgetFeatures);
  auto* panel = new QWidget;
  auto* layout = new QVBoxLayout(panel);
  const study::Task& task = flow.task_definition();
  layout->addWidget(wrapped(QString::fromStdString(task.instructions)));
  const std::vector<double> target = flow.target_params();
  std::unique_ptr<RenderThread> thread;
  if (!target.empty()) {
    auto* picture = new QLabel("(rendering the model to replicate)");
    picture->setFixedSize(256, 256);
    picture->setAlignment(Qt::AlignCenter);
    layout->addWidget(new QLabel("Your first model:"));
    layout->addWidget(picture);
    thread = std::make_unique<RenderThread>(space, std::make_shared<MeshCache>(), "target");
    QObject::connect(thread->worker(), &RenderWorker::ready, picture, [picture](const RenderResult& r) {
      if (!r.image.isNull()) picture->setPixmap(QPixmap::fromImage(r.image));
    });
    RenderJob job;
    job.raw = space->spec().denormalize(target);
    job.width = job.height = 256;
    thread->worker()->submit({job});
  }
  auto* clock = new QLabel;
  layout->addWidget(clock);
  auto* done = new QPushButton("Done");
  done->setMinimumHeight(48);
  layout->addWidget(done);
  layout->addStretch(1);
  dock->setWidget(panel);
  window.addDockWidget(Qt::RightDockWidgetArea, dock);

  bool finished = false;
  auto finish = [&](bool timed_out) {
    if (finished) return;
    int satisfied = -1;
    if (task.kind == study::TaskKind::kReplicate && task.ask_satisfied)
      satisfied = QMessageBox::question(&window, "Replica", "Are you satisfied with your replica?",
                                        QMessageBox::Yes | QMessageBox::No) == QMessageBox::Yes;
    std::vector<float> latent;
    if (interface == study::Interface::kNavigation && window.controller()) {
      const Eigen::VectorXf& z = window.controller()->state().current;
      latent.assign(z.data(), z.data() + z.size());
    }
    flow.finish_task(study::now_ms(), space->spec().normalize(window.currentParams()), latent, satisfied,
                     timed_out);
    finished = true;
    window.close();
  };
  QObject::connect(done, &QPushButton::clicked, &window, [&] { finish(false); });
  flow.begin_task(study::now_ms());
  QTimer timer;
  auto tick = [&] {
    const int64_t left = flow.remaining_ms(study::now_ms());
    if (left < 0) return;
    clock->setText(QString("Time left: %1:%2").arg(left / 60000).arg((left / 1000) % 60, 2, 10, QChar('0')));
    if (left == 0) {
      QMessageBox::information(&window, "Time", "The time for this task is up.");
      finish(true);
    }
  };
  QObject::connect(&timer, &QTimer::timeout, &window, tick);
  tick();
  timer.start(1000);
  window.resize(1500, 950);
  window.show();
  QEventLoop loop;
  QObject::connect(qApp, &QApplication::lastWindowClosed, &loop, &QEventLoop::quit);
  auto* closeWatch = new QTimer(&window);
  QObject::connect(closeWatch, &QTimer::timeout, &loop, [&] {
    if (!window.isVisible()) loop.quit();
  });
  closeWatch->start(200);
  loop.exec();
  return finished;
}

bool questionnaire_page(StudyFlow& flow) {
  const std::vector<Question> questions = flow.questions();
  QDialog dialog;
  dialog.setWindowTitle("Questionnaire");
  auto* outer = new QVBoxLayout(&dialog);
  outer->addWidget(
      wrapped(QString("Please rate each statement from 1 (strongly disagree) to %1 (strongly agree).")
                  .arg(flow.scale())));
  auto* scroll = new QScrollArea;
  auto* body = new QWidget;
  auto* grid = new QGridLayout(body);
  std::vector<QButtonGroup*> groups;
  for (size_t q = 0; q < questions.size(); ++q) {
    const Question& question = questions[q];
    const QString text =
        (question.label.empty() ? QString() : QString::fromStdString(question.label) + ": ") +
        QString::fromStdString(question.text);
    grid->addWidget(wrapped(text), int(q), 0);
    auto* group = new QButtonGroup(&dialog);
    for (int v = 1; v <= flow.scale(); ++v) {
      auto* button = new QRadioButton(QString::number(v));
      group->addButton(button, v);
      grid->addWidget(button, int(q), v);
    }
    groups.push_back(group);
  }
  scroll->setWidget(body);
  scroll->setWidgetResizable(true);
  outer->addWidget(scroll, 1);
  auto* submit = new QPushButton("Submit");
  submit->setEnabled(false);
  for (QButtonGroup* g : groups)
    QObject::connect(g, &QButtonGroup::idClicked, submit, [&groups, submit] {
      bool all = true;
      for (QButtonGroup* each : groups) all = all && each->checkedId() > 0;
      submit->setEnabled(all);
    });
  QObject::connect(submit, &QPushButton::clicked, &dialog, &QDialog::accept);
  outer->addWidget(submit, 0, Qt::AlignRight);
  dialog.resize(900, 700);
  if (dialog.exec() != QDialog::Accepted) return false;
  std::vector<int> values;
  for (QButtonGroup* g : groups) values.push_back(g->checkedId());
  flow.submit(values, study::now_ms());
  return true;
}

// The participant flow, page by page; a person is at the screen, so errors also show a dialog.
int run_study_pages(const study::Study& s, StudyFlow& flow, const QString& db_path, const QString& bundle,
                    const std::shared_ptr<const train::ModelSpace>& space) {
  try {
    std::printf("study %s: participant %s (%s), database %s\n", s.name.c_str(), flow.participant_id().c_str(),
                flow.resumed() ? "resumed" : "new", qPrintable(db_path));
    std::fflush(stdout);
    const QString resume =
        QString("To continue later: --participant %1").arg(QString::fromStdString(flow.participant_id()));
    if (!message_page("Instructions", QString::fromStdString(s.instructions) + "\n\n" + resume, "Start"))
      return 1;
    flow.next();
    while (flow.step() != FlowStep::kFinished) {
      switch (flow.step()) {
        case FlowStep::kCatalog:
          if (!catalog_page(flow, space)) return 1;
          flow.next();
          break;
        case FlowStep::kTask:
          if (!message_page(QString("Application %1").arg(QString::fromStdString(flow.task_label())),
                            QString("You will now use application %1.\n\n%2")
                                .arg(QString::fromStdString(flow.task_label()),
                                     QString::fromStdString(flow.task_definition().instructions)),
                            "Begin"))
            return 1;
          if (!task_page(flow, db_path, bundle, space)) return 1;
          break;
        case FlowStep::kQuestionnaire:
          if (!questionnaire_page(flow)) return 1;
          break;
        default:
          flow.next();
          break;
      }
    }
    message_page("Thank you", "The study is complete. Thank you for taking part.", "Close");
    return 0;
  } catch (const std::exception& e) {
    printError(QString::fromStdString(e.what()));
    QMessageBox::critical(nullptr, "Study", QString::fromStdString(e.what()));
    return 2;
  }
}

}  // namespace

int run_study(const StudyRunOptions& options) {
  QApplication::setQuitOnLastWindowClosed(false);
  // Until the first page shows, nobody is at the screen to read a dialog: errors are one line, exit 2.
  std::optional<study::Study> s;
  std::shared_ptr<const train::ModelSpace> space;
  std::unique_ptr<study::StudyDb> db;
  std::unique_ptr<StudyFlow> flow;
  QString db_path, bundle;
  bool created_db = false;
  try {
    s = study::read_study(options.studyPath.toStdString());
    const QFileInfo file(options.studyPath);
    db_path = options.dbPath.isEmpty() ? file.absolutePath() + "/" + file.completeBaseName() + ".sqlite"
                                       : options.dbPath;
    bundle = QString::fromStdString(s->bundle.empty() ? study::resolve_bundle(s->model) : s->bundle);
    space = train::ModelSpace::open(bundle.toStdString());
    if (space->model().name() != s->model)
      throw ValidationError(QString("the study %1 is for model '%2', the bundle %3 is for '%4'")
                                .arg(options.studyPath, QString::fromStdString(s->model), bundle,
                                     QString::fromStdString(space->model().name()))
                                .toStdString());
    check_outputs(
        {{"--study", options.studyPath.toStdString()}, {"bundle", bundle.toStdString()}},
        {{"--study-db", storage::is_postgres_uri(db_path.toStdString()) ? "" : db_path.toStdString()}});
    created_db = !QFileInfo::exists(db_path);
    db = std::make_unique<study::StudyDb>(db_path.toStdString());
    flow = std::make_unique<StudyFlow>(*db, *s, options.participant.toStdString());
  } catch (const std::exception& e) {
    // procspace::Error names the file and field; other exceptions (a JSON library's) get the study's name.
    const QString what = QString::fromStdString(e.what());
    printError(dynamic_cast<const Error*>(&e)
                   ? what
                   : QString("cannot start the study %1: %2").arg(options.studyPath, what));
    flow.reset();
    db.reset();
    if (created_db && !db_path.isEmpty()) QFile::remove(db_path);  // a failed start leaves no new database
    return 2;
  }
  return run_study_pages(*s, *flow, db_path, bundle, space);
}

}  // namespace procspace::explorer
