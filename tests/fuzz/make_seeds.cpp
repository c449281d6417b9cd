// Writes the seed corpus of every fuzz target under OUT/<target>/ (scripts/fuzz --seeds copies it into
// tests/fuzz/corpus/): small valid files made with the project's own writers.
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "fuzz_support.hpp"
#include "procspace/explorer/session.hpp"
#include "procspace/features/textons.hpp"
#include "procspace/models/atomic_file.hpp"
#include "procspace/models/mesh_io.hpp"
#include "procspace/models/npy.hpp"
#include "procspace/models/params_io.hpp"
#include "procspace/models/procedural_model.hpp"
#include "procspace/sampling/ctree.hpp"
#include "procspace/sampling/dataset.hpp"
#include "procspace/sampling/kde/csv.hpp"
#include "procspace/sampling/kde/landmark_store.hpp"
#include "procspace/study/study.hpp"
#include "procspace/study/study_db.hpp"
#include "procspace/train/bundle.hpp"

namespace fs = std::filesystem;
using namespace procspace;

namespace {

fs::path out_root;

void seed(const std::string& target, const std::string& name, const std::string& bytes) {
  fs::create_directories(out_root / target);
  fuzz::write_bytes((out_root / target / name).string(), bytes);
}

// The files of a folder, joined with the separator the multi-file targets split at.
std::string joined(const std::string& dir, std::initializer_list<const char*> names) {
  std::string out;
  for (const char* name : names) {
    if (!out.empty()) out += fuzz::kFileSeparator;
    out += read_file(dir + "/" + name);
  }
  return out;
}

// Three rows of containers (as tests/sampling/dataset_test.cpp).
Dataset small_dataset() {
  const ParamSpec& spec = model("containers").spec();
  Dataset d;
  d.model = "containers";
  d.spec_hash = spec.hash();
  d.seed = 42;
  d.sample_seeds = {7, 8, 9};
  d.energies = {0.5, 0.3, 0.25};
  d.converged = true;
  d.pool_size = 5;
  d.feature_source.layout = {{"view0.shape_context", 0, 2}, {"view1.shape_context", 2, 2}};
  d.ctree_newick = "((0,1),2,(3,4));";
  d.selected_leaves = {0, 2, 4};
  d.params = {3, spec.size(), {}};
  for (size_t i = 0; i < 3 * spec.size(); ++i) d.params.data.push_back(float(i % 5) / 4.0f);
  d.features = {3, 4, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}};
  return d;
}

// A small untrained params-only bundle (as tests/common/random_bundle.hpp), code size 2.
train::Bundle small_bundle(const std::string& model_name) {
  const ParamSpec& spec = model(model_name).spec();
  train::Bundle b;
  b.model = model_name;
  b.spec_hash = spec.hash();
  b.inputs = train::InputMode::kParams;
  b.denoise = train::DenoiseMode::kNone;
  b.architecture = train::Architecture::from_input(int(spec.size()), 0, 2);
  const train::Architecture& a = b.architecture;
  b.input_mean = Eigen::VectorXf::Constant(a.input_dim(), 0.5f);
  b.input_scale = Eigen::VectorXf::Constant(a.input_dim(), 0.3f);
  auto layer = [](int in, int out, train::Activation act) {
    train::DenseLayer l;
    l.weight = Eigen::MatrixXf::Constant(out, in, 0.01f);
    l.bias = Eigen::VectorXf::Constant(out, 0.1f);
    l.activation = act;
    return l;
  };
  using train::Activation;
  b.encoder = {layer(a.input_dim(), a.h1, Activation::kTanh), layer(a.h1, a.h2, Activation::kTanh),
               layer(a.h2, a.code, Activation::kTanh)};
  b.decoder = {layer(a.code, a.h2, Activation::kTanh), layer(a.h2, a.h1, Activation::kTanh),
               layer(a.h1, a.input_dim(), Activation::kLinear)};
  b.latent_min = Eigen::VectorXf::Constant(a.code, -0.8f);
  b.latent_max = Eigen::VectorXf::Constant(a.code, 0.8f);
  b.history.push_back({"finetune", 1, 1.0, -1.0});
  b.validate();
  return b;
}

// A tetrahedron of two parts: small, and every writer and reader path (normals, parts) is taken.
Mesh small_mesh() {
  Mesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  mesh.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  mesh.parts = {Part::kBody, Part::kBody, Part::kHandle, Part::kHandle};
  mesh.compute_normals();
  return mesh;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_fuzz_seeds OUT_DIR\n";
    return 2;
  }
  out_root = argv[1];
  const std::string work = fuzz::reset_scratch("seeds");

  for (const std::string& name : model_names()) {
    const ProceduralModel& m = model(name);
    const Preset& p = m.presets().front();
    seed("fuzz_params_json", name + ".json", params_to_json(m, m.preset(p.name)));
  }

  seed("fuzz_npy", "3x4.npy", encode_npy({3, 4, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}}));
  seed("fuzz_npy", "1x1.npy", encode_npy({1, 1, {0.5f}}));

  const Mesh mesh = small_mesh();
  for (const char* ext : {"obj", "ply", "glb"}) {
    const std::string path = work + "/mesh." + ext;
    write_mesh(mesh, path);
    seed(std::string("fuzz_mesh_") + ext, std::string("tetrahedron.") + ext, read_file(path));
  }

  save_dataset(small_dataset(), work + "/dataset");
  seed("fuzz_dataset", "containers",
       joined(work + "/dataset", {"manifest.json", "params.npy", "features.npy"}));

  for (const std::string& name : model_names()) {
    train::write_bundle(small_bundle(name), work + "/bundle-" + name);
    seed("fuzz_bundle", name, joined(work + "/bundle-" + name, {"manifest.json", "weights.bin"}));
  }

  seed("fuzz_kde_csv", "rows.csv", "0.1,0.2,0.3\n0.4,0.5,0.6\n# comment\n\n1,0,0.5\n");
  seed("fuzz_kde_csv", "one.csv", "0.25,0.75,1e-3\n");
  for (const std::string& name : model_names()) {
    const ProceduralModel& m = model(name);
    std::string csv;
    for (const Param& p : m.spec().params()) csv += (csv.empty() ? "" : ",") + p.name;
    for (const Preset& p : m.presets()) {
      csv += '\n';
      const Params raw = m.preset(p.name);
      for (size_t i = 0; i < raw.size(); ++i) csv += fmt::format("{}{}", i ? "," : "", raw[i]);
    }
    seed("fuzz_feature_csv", name + ".csv", csv + '\n');
  }
  seed("fuzz_feature_csv", "two_columns.csv",
       "body.height , body.radius_bottom\r\n\n0.8,0.3\r\n1e-0, 1e-1\n");
  seed("fuzz_quartets", "labels.txt", "# ab|cd weight\na b c d 0.5\na c b e\nx y z w 1e-3\n");
  seed("fuzz_quartets", "numbers.txt", "0 1 2 3\n0 2 1 4 0.25\n");
  seed("fuzz_newick", "dataset.nwk", "((0,1),2,(3,4));");
  seed("fuzz_newick", "quoted.nwk", "(('a b':0.5,c)x:1,'d''e',(f,g));");

  for (const std::string& name : model_names())
    seed("fuzz_study", name + ".json", study::to_json(study::default_study(name)));

  {
    TextonDictionary dictionary;
    for (int i = 0; i < 2 * dictionary.filters; ++i) dictionary.centers.push_back(0.01f * float(i));
    dictionary.source = "fuzz seed, 2 textons";
    write_texton_dictionary(dictionary, work + "/textons.json");
    seed("fuzz_textons", "two.json", read_file(work + "/textons.json"));
  }

  explorer::Session session;
  session.bundle_path = "data/bundles/containers";
  session.state.current = Eigen::Vector3f(0.1f, -0.2f, 0.3f);
  session.state.saved = {{"first", Eigen::Vector3f(0.0f, 0.5f, -0.5f)}};
  session.state.sliders = {0.25, 0.5};
  seed("fuzz_session", "session.json", explorer::session_to_json(session));

  {
    const std::string path = work + "/landmarks.sqlite";
    {
      kde::LandmarkStore store(path);
      for (const std::string& name : model_names()) store.seed_presets(model(name));
    }
    seed("fuzz_landmark_store", "presets.sqlite", read_file(path));
  }
  {
    const std::string path = work + "/study.sqlite";
    {
      study::StudyDb db(path);
      db.bind(study::default_study("containers"));
      db.add_participant({"p1", 0, "A", false, 0, 1, -1});
      study::Event e;
      e.session_id = "s1";
      e.timestamp_ms = 5;
      e.pane = "navigation";
      e.action = "move +x";
      e.latent = {0.1f, 0.2f, 0.3f};
      db.record(e);
    }
    seed("fuzz_study_db", "one_participant.sqlite", read_file(path));
  }
  return 0;
}
