// What pbf records about the files it writes (DIR/.pbf/run.txt for `pbf run`, DIR/.pbf/files/
// for `pbf surface`, `pbf mesh` and `pbf preview`) against what is on disk: every file pbf wrote
// is listed, under the hash of the folder's scene, and a frame it could not write is not. The
// records are read here line by line (not through pbf's Manifest), and the expected files are
// spelled out, so a writer that stops recording a file, or records the wrong one, fails here; and
// what the records are for is checked too: a resume goes past the files post-processing wrote,
// and a fresh run of a changed scene clears every one of them (and nothing of the user's).
#include <catch2/catch.hpp>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "pbf/preview.hpp"
#include "pbf/surface.hpp"
#include "support/files.hpp"
#include "support/run_pbf.hpp"
#include "support/temp_dir.hpp"

using namespace pbf;
using namespace pbf::test;

namespace {

/// path -> hash of the `file <hash> <path>` lines of one record file.
std::map<std::string, std::string> file_lines(const fs::path& record) {
  std::map<std::string, std::string> files;
  std::istringstream in(read_file(record));
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    std::string kind, hash, path;
    if (words >> kind >> hash >> path && kind == "file") files[path] = hash;
  }
  return files;
}

/// The union of the records of one tool: DIR/.pbf/files/<tool>-*.txt.
std::map<std::string, std::string> tool_records(const fs::path& dir, const std::string& tool) {
  std::map<std::string, std::string> files;
  std::error_code ec;
  for (fs::directory_iterator it(dir / ".pbf/files", ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(tool + "-", 0) == 0 && it->path().extension() == ".txt")
      for (const auto& [path, hash] : file_lines(it->path())) files[path] = hash;
  }
  return files;
}

std::set<std::string> paths_of(const std::map<std::string, std::string>& records) {
  std::set<std::string> paths;
  for (const auto& entry : records) paths.insert(entry.first);
  return paths;
}

/// Regular files under `dir` (relative, with '/'), outside .pbf/.
std::set<std::string> files_on_disk(const fs::path& dir) {
  std::set<std::string> files;
  for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator(); ++it) {
    if (it->path().filename() == ".pbf") {
      it.disable_recursion_pending();
      continue;
    }
    if (it->is_regular_file()) files.insert(it->path().lexically_relative(dir).generic_string());
  }
  return files;
}

std::string frame_name(const std::string& folder, const std::string& name, int f, const std::string& ext) {
  char number[16];
  std::snprintf(number, sizeof number, "%04d", f);
  return folder + "/" + name + "." + number + "." + ext;
}

std::string show(const std::set<std::string>& paths) {
  std::string text;
  for (const std::string& p : paths) text += "  " + p + "\n";
  return text;
}

const char* const kPostScene = R"(name: rec
output:
  fps: 30
  frames: 4
  mesh: { formats: [ply, vtp, obj] }
  preview: { width: 64, height: 36 }
solver: { particle_spacing: 0.05 }
domain: { min: [0, 0, 0], max: [0.5, 0.4, 0.3] }
fluid:
  - box: { min: [0, 0, 0], max: [0.2, 0.2, 0.3] }
)";

}  // namespace

TEST_CASE("pbf surface --mesh, pbf mesh and pbf preview record exactly the files they wrote, under the run's hash",
          "[farm][records]") {
  if (!surface_available() || !preview_available()) return;  // built without OpenVDB or OSMesa
  const fs::path tmp = fresh_dir("records");
  const fs::path dir = tmp / "out";
  std::ofstream(tmp / "rec.yaml") << kPostScene;
  REQUIRE(run_pbf("run " + shell_arg(tmp / "rec.yaml") + " -o " + shell_arg(dir) + " -q").status == 0);
  const std::map<std::string, std::string> run = file_lines(dir / ".pbf/run.txt");
  REQUIRE(run.count("scene.yaml"));
  const std::string hash = run.at("scene.yaml");

  // Frame 2 missing from the sequence, frame 3 unreadable: neither can be written.
  fs::remove(dir / "particles/rec.0002.vtu");
  std::ofstream(dir / "particles/rec.0003.vtu", std::ios::trunc) << "not a vtu";
  const CommandResult surface = run_pbf("surface " + shell_arg(dir) + " --mesh -q");
  const CommandResult preview = run_pbf("preview " + shell_arg(dir) + " -q");
  const CommandResult mesh = run_pbf("mesh " + shell_arg(dir) + " --frames 4 -q");
  INFO(surface.output << preview.output << mesh.output);
  // Without --frames the whole sequence 0..4 is asked for: the gap and the bad file fail, exit 1.
  CHECK(surface.status == 1);
  CHECK(preview.status == 1);
  CHECK(mesh.status == 0);
  for (const CommandResult* r : {&surface, &preview}) {
    CHECK(r->output.find("frame 2 failed") != std::string::npos);
    CHECK(r->output.find("frame 3 failed") != std::string::npos);
  }

  std::set<std::string> want_surface{"mesh/rec.pvd"}, want_preview, want_mesh{"mesh/rec.pvd"};
  for (int f : {0, 1, 4}) {
    want_surface.insert(frame_name("surface", "rec", f, "vdb"));
    for (const char* ext : {"ply", "vtp", "obj"}) want_surface.insert(frame_name("mesh", "rec", f, ext));
    want_preview.insert(frame_name("preview", "rec", f, "png"));
  }
  for (const char* ext : {"ply", "vtp", "obj"}) want_mesh.insert(frame_name("mesh", "rec", 4, ext));
  std::set<std::string> written;  // what the tools wrote: everything on disk but the run's files
  for (const std::string& p : files_on_disk(dir))
    if (!run.count(p)) written.insert(p);
  std::set<std::string> want = want_surface;
  want.insert(want_preview.begin(), want_preview.end());
  INFO("written:\n" << show(written));
  REQUIRE(written == want);  // frames 0, 1, 4 and nothing of 2 or 3

  const auto surface_records = tool_records(dir, "surface");
  const auto preview_records = tool_records(dir, "preview");
  const auto mesh_records = tool_records(dir, "mesh");
  INFO("surface recorded:\n" << show(paths_of(surface_records)) << "preview recorded:\n"
                             << show(paths_of(preview_records)) << "mesh recorded:\n" << show(paths_of(mesh_records)));
  CHECK(paths_of(surface_records) == want_surface);
  CHECK(paths_of(preview_records) == want_preview);
  CHECK(paths_of(mesh_records) == want_mesh);
  for (const auto* records : {&surface_records, &preview_records, &mesh_records})
    for (const auto& [path, h] : *records) {
      INFO(path);
      CHECK(h == hash);  // the version of the scene the folder's run recorded
    }

  // What the records are for. A resume of finished frames with the surface, meshes and previews
  // enabled passes over the files post-processing wrote (pbf's own), and does nothing.
  std::string all = kPostScene;
  all.replace(all.find("mesh: {"), 7, "surface: { enabled: true }\n  mesh: { enabled: true,");
  all.replace(all.find("preview: {"), 10, "preview: { enabled: true,");
  std::ofstream(tmp / "all.yaml") << all;
  const CommandResult resume = run_pbf("run " + shell_arg(tmp / "all.yaml") + " -o " + shell_arg(dir) + " --frames 0:1 --resume");
  INFO(resume.output);
  CHECK(resume.status == 0);
  // A fresh run of a changed scene removes every one of them, and no file of the user's.
  std::string changed = kPostScene;
  changed.replace(changed.find("0.05"), 4, "0.04");
  std::ofstream(tmp / "changed.yaml") << changed;
  std::ofstream(dir / "mesh/notes.txt") << "mine\n";
  const CommandResult fresh = run_pbf("run " + shell_arg(tmp / "changed.yaml") + " -o " + shell_arg(dir) + " -q");
  INFO(fresh.output);
  REQUIRE(fresh.status == 0);
  std::set<std::string> left;
  for (const std::string& p : files_on_disk(dir))
    if (p.rfind("particles/", 0) != 0 && p.rfind("checkpoints/", 0) != 0) left.insert(p);
  INFO("left:\n" << show(left));
  CHECK(left == std::set<std::string>{"mesh/notes.txt", "scene.yaml", "stats.csv"});
}

TEST_CASE("pbf run records exactly the files it wrote, and a fresh run of a changed scene removes them all",
          "[farm][records]") {
  const bool surfaces = surface_available(), previews = preview_available();
  const fs::path tmp = fresh_dir("run-records");
  const fs::path dir = tmp / "out";
  std::string text = R"(name: every
output:
  fps: 30
  frames: 3
  checkpoint_every: 2
  particles: { format: [vtu, ply] }
)";
  if (surfaces) text += "  surface: { enabled: true }\n  mesh: { enabled: true, formats: [ply, vtp, obj] }\n";
  if (previews) text += "  preview: { enabled: true, width: 64, height: 36 }\n";
  text += R"(solver: { particle_spacing: 0.05 }
domain: { min: [0, 0, 0], max: [0.5, 0.4, 0.3] }
fluid:
  - box: { min: [0, 0, 0], max: [0.2, 0.2, 0.3] }
colliders:
  - box: { min: [0.3, 0, 0.1], max: [0.4, 0.1, 0.2] }
    animation: { keys: [{ time: 0 }, { time: 0.1, translate: [0.02, 0, 0] }] }
)";
  std::ofstream(tmp / "every.yaml") << text;
  const CommandResult r = run_pbf("run " + shell_arg(tmp / "every.yaml") + " -o " + shell_arg(dir) + " -q");
  INFO(r.output);
  REQUIRE(r.status == 0);

  std::set<std::string> want{"scene.yaml", "stats.csv", "colliders.csv", "particles/every.pvd"};
  if (surfaces) want.insert("mesh/every.pvd");
  for (int f = 0; f <= 3; ++f) {
    want.insert(frame_name("particles", "every", f, "vtu"));
    want.insert(frame_name("particles", "every", f, "ply"));
    if (surfaces) {
      want.insert(frame_name("surface", "every", f, "vdb"));
      for (const char* ext : {"ply", "vtp", "obj"}) want.insert(frame_name("mesh", "every", f, ext));
    }
    if (previews) want.insert(frame_name("preview", "every", f, "png"));
  }
  for (int f : {2, 3}) want.insert(frame_name("checkpoints", "every", f, "pbfck"));  // every 2 frames and the last
  const std::map<std::string, std::string> run = file_lines(dir / ".pbf/run.txt");
  INFO("on disk:\n" << show(files_on_disk(dir)) << "recorded:\n" << show(paths_of(run)));
  REQUIRE(files_on_disk(dir) == want);
  CHECK(paths_of(run) == want);
  std::set<std::string> hashes;
  for (const auto& entry : run) hashes.insert(entry.second);
  CHECK(hashes.size() == 1);  // one version of the scene

  // A fresh run of the changed scene, particles only: nothing of the first version is left.
  const std::string changed = "name: every\noutput: { fps: 30, frames: 1 }\nsolver: { particle_spacing: 0.04 }\n"
                              "domain: { min: [0, 0, 0], max: [0.5, 0.4, 0.3] }\n"
                              "fluid:\n  - box: { min: [0, 0, 0], max: [0.2, 0.2, 0.3] }\n";
  std::ofstream(tmp / "changed.yaml") << changed;
  const CommandResult fresh = run_pbf("run " + shell_arg(tmp / "changed.yaml") + " -o " + shell_arg(dir) + " -q");
  INFO(fresh.output);
  REQUIRE(fresh.status == 0);
  CHECK(files_on_disk(dir) == std::set<std::string>{"scene.yaml", "stats.csv", "particles/every.pvd",
                                                    "particles/every.0000.vtu", "particles/every.0001.vtu",
                                                    "checkpoints/every.0001.pbfck"});
}
