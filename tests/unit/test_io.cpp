/// @file test_io.cpp
/// @brief Output files: atomic writes, frame names, VTU and PVD read back with VTK's own
/// readers (bit-exact), read errors as IoError, stats.csv.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkFloatArray.h>
#include <vtkNew.h>
#include <vtkPLYReader.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <sys/stat.h>

#include <chrono>
#include <functional>
#include <numeric>
#include <thread>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>
#include <random>

#include "support/bits.hpp"
#include "support/failing_writes.hpp"
#include "support/files.hpp"
#include "support/temp_dir.hpp"
#include "pbf/checkpoint.hpp"
#include "pbf/hash.hpp"
#include "pbf/output_folder.hpp"
#include "pbf/io.hpp"

using namespace pbf;
using namespace pbf::test;

namespace {

/// Random particles (fixed seed) plus values whose bits a lossy path would change:
/// negative zero, the smallest subnormal, the largest float, the largest id.
ParticleFrame random_frame(std::size_t n, int frame_number, double time, unsigned seed = 12345) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  ParticleFrame frame;
  frame.frame = frame_number;
  frame.time = time;
  for (std::size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) frame.positions.push_back(unit(rng) * 3.0f);
    for (int c = 0; c < 3; ++c) frame.velocities.push_back(unit(rng) * 10.0f);
    frame.densities.push_back(1000.0f + 50.0f * unit(rng));
    frame.ids.push_back(static_cast<uint32_t>(rng()));
  }
  if (n >= 2) {
    frame.positions[0] = -0.0f;
    frame.velocities[1] = std::numeric_limits<float>::denorm_min();
    frame.densities[1] = std::numeric_limits<float>::max();
    frame.ids[0] = 0xFFFFFFFFu;
  }
  return frame;
}

using pbf::test::same_bits;  // of two vectors; the overload below compares a vector with a VTK array

/// True when the VTK array holds exactly these bytes (so -0.0 and 0.0 differ).
template <class T>
bool same_bits(const std::vector<T>& expected, vtkDataArray* actual) {
  return actual && static_cast<std::size_t>(actual->GetNumberOfValues()) == expected.size() &&
         static_cast<std::size_t>(actual->GetDataTypeSize()) == sizeof(T) &&
         std::memcmp(actual->GetVoidPointer(0), expected.data(), expected.size() * sizeof(T)) == 0;
}

vtkSmartPointer<vtkUnstructuredGrid> read_with_vtk(const fs::path& path) {
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  return reader->GetOutput();
}

/// Redirects file descriptor 2 into a file for its lifetime; text() says what was printed.
class StderrCapture {
 public:
  explicit StderrCapture(fs::path file) : file_(std::move(file)) {
    std::cerr.flush();
    std::fflush(stderr);
    saved_ = ::dup(2);
    const int fd = ::open(file_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    ::dup2(fd, 2);
    ::close(fd);
  }
  ~StderrCapture() { restore(); }
  std::string text() {
    restore();
    return read_file(file_);
  }

 private:
  void restore() {
    if (saved_ < 0) return;
    std::cerr.flush();
    std::fflush(stderr);
    ::dup2(saved_, 2);
    ::close(saved_);
    saved_ = -1;
  }
  fs::path file_;
  int saved_ = -1;
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// write_atomically

TEST_CASE("write_atomically writes through a hidden temporary beside the final file", "[io][atomic]") {
  const fs::path dir = fresh_dir("io");
  const fs::path final_path = dir / "nested/deeper/result.txt";
  fs::path seen_temp;
  write_atomically(final_path, [&](const fs::path& temp) {
    seen_temp = temp;
    write_file(temp, "new content");
  });
  CHECK(seen_temp.parent_path() == final_path.parent_path());
  // .result.txt.tmp.<host tag>.<pid>.<random>: unique across hosts and containers
  const std::string temp_name = seen_temp.filename().string();
  CHECK(temp_name.rfind(".result.txt.tmp.", 0) == 0);
  CHECK(temp_name.find("." + std::to_string(::getpid()) + ".") != std::string::npos);
  CHECK(read_file(final_path) == "new content");
  CHECK(names_in(final_path.parent_path()) == std::vector<std::string>{"result.txt"});
}

TEST_CASE("write_atomically leaves the previous file untouched when writing throws", "[io][atomic]") {
  const fs::path dir = fresh_dir("io");
  const fs::path final_path = dir / "stats.csv";
  auto failing_write = [](const fs::path& temp) {
    write_file(temp, "half a fi");
    throw std::runtime_error("disk on fire");
  };

  SECTION("no previous file: nothing at all remains") {
    CHECK_THROWS_WITH(write_atomically(final_path, failing_write), "disk on fire");
    CHECK(names_in(dir).empty());
  }
  SECTION("previous file: its content is unchanged and no temporary remains") {
    write_text_atomically(final_path, "old content\n");
    CHECK_THROWS_WITH(write_atomically(final_path, failing_write), "disk on fire");
    CHECK(read_file(final_path) == "old content\n");
    CHECK(names_in(dir) == std::vector<std::string>{"stats.csv"});
  }
}

TEST_CASE("write_atomically reports folders it cannot create and renames that fail", "[io][atomic]") {
  const fs::path dir = fresh_dir("io");
  write_file(dir / "plain_file", "x");

  SECTION("parent is a file") {
    const fs::path target = dir / "plain_file/sub/out.vtu";
    try {
      write_text_atomically(target, "data");
      FAIL("no IoError");
    } catch (const IoError& e) {
      CHECK_THAT(e.what(), Catch::Contains((dir / "plain_file").string()));
      CHECK_THAT(e.what(), Catch::Contains("cannot create folder"));
      CHECK_THAT(e.what(), Catch::Contains(std::strerror(ENOTDIR)));
    }
  }
  SECTION("final path is a non-empty folder") {
    const fs::path target = dir / "occupied";
    fs::create_directories(target / "inside");
    try {
      write_text_atomically(target, "data");
      FAIL("no IoError");
    } catch (const IoError& e) {
      CHECK_THAT(e.what(), Catch::Contains(target.string()));
      CHECK_THAT(e.what(), Catch::Contains("cannot rename"));
    }
    CHECK(names_in(dir) == std::vector<std::string>{"occupied", "plain_file"});
  }
  SECTION("write produced no file") {
    CHECK_THROWS_AS(write_atomically(dir / "nothing.txt", [](const fs::path&) {}), IoError);
    CHECK(names_in(dir) == std::vector<std::string>{"plain_file"});
  }
}

// ---------------------------------------------------------------------------------------------
// Frame names

TEST_CASE("frame_file_name pads to four digits and grows past them", "[io][frames]") {
  CHECK(frame_file_name("dam_break", 7, "vtu") == "dam_break.0007.vtu");
  CHECK(frame_file_name("dam_break", 0, "vdb") == "dam_break.0000.vdb");
  CHECK(frame_file_name("dam_break", 9999, "png") == "dam_break.9999.png");
  CHECK(frame_file_name("dam_break", 12345, "vtu") == "dam_break.12345.vtu");
  CHECK(frame_file_name("a.b", 3, "pbfck") == "a.b.0003.pbfck");
}

TEST_CASE("list_frames finds exactly <name>.<digits>.<ext>, ascending", "[io][frames]") {
  const fs::path dir = fresh_dir("io");
  CHECK(list_frames(dir / "missing", "dam", "vtu").empty());

  for (const char* name : {"dam.0010.vtu", "dam.0002.vtu", "dam.12345.vtu", "dam.0000.vtu",
                           ".dam.0003.vtu.tmp.4242",  // a temporary of write_atomically
                           "dam.0004.vtu.bak", "dam.0005.vtp", "dam.00x6.vtu", "dam..vtu",
                           "dam_big.0007.vtu", "other.0008.vtu", "xdam.0009.vtu",
                           "dam.7.vtu", "dam.00011.vtu"}) {  // not the padding frame_file_name writes
    write_file(dir / name, "");
  }
  fs::create_directory(dir / "dam.0020.vtu");  // a folder, not a frame
  CHECK(list_frames(dir, "dam", "vtu") == std::vector<int>{0, 2, 10, 12345});
  CHECK(list_frames(dir, "dam_big", "vtu") == std::vector<int>{7});
  CHECK(list_frames(dir, "dam", "vdb").empty());
}

// ---------------------------------------------------------------------------------------------
// VTU

TEST_CASE("write_vtu writes an appended zlib-compressed VTU that VTK reads back bit-exact", "[io][vtu]") {
  const fs::path dir = fresh_dir("io");
  const ParticleFrame frame = random_frame(1000, 7, 7.0 / 24.0);
  const fs::path path = dir / "dam_break.0007.vtu";
  write_vtu(frame, path);
  CHECK(names_in(dir) == std::vector<std::string>{"dam_break.0007.vtu"});

  SECTION("XML header: appended raw data, zlib, 64-bit block headers") {
    const std::string text = read_file(path);
    const std::string header = text.substr(0, text.find("<AppendedData"));
    CHECK_THAT(header, Catch::Contains("type=\"UnstructuredGrid\""));
    CHECK_THAT(header, Catch::Contains("compressor=\"vtkZLibDataCompressor\""));
    CHECK_THAT(header, Catch::Contains("header_type=\"UInt64\""));
    CHECK_THAT(header, Catch::Contains("format=\"appended\""));
    CHECK_THAT(text, Catch::Contains("<AppendedData encoding=\"raw\">"));
    CHECK(text.size() < 1000 * (12 + 12 + 4 + 4 + 8 + 8 + 1));  // smaller than the raw arrays
  }

  SECTION("vtkXMLUnstructuredGridReader sees points, vertex cells, arrays and TimeValue") {
    vtkSmartPointer<vtkUnstructuredGrid> grid = read_with_vtk(path);
    REQUIRE(grid);
    REQUIRE(grid->GetNumberOfPoints() == 1000);
    vtkDataArray* points = grid->GetPoints()->GetData();
    CHECK(points->GetDataType() == VTK_FLOAT);
    CHECK(points->GetNumberOfComponents() == 3);
    CHECK(same_bits(frame.positions, points));

    REQUIRE(grid->GetNumberOfCells() == 1000);
    bool all_vertices = true;
    for (vtkIdType i = 0; i < 1000; ++i) {
      vtkIdType count = 0;
      const vtkIdType* ids = nullptr;
      grid->GetCellPoints(i, count, ids);
      all_vertices = all_vertices && grid->GetCellType(i) == VTK_VERTEX && count == 1 && ids[0] == i;
    }
    CHECK(all_vertices);

    vtkPointData* pd = grid->GetPointData();
    REQUIRE(pd->GetNumberOfArrays() == 3);
    vtkDataArray* velocity = pd->GetArray("velocity");
    vtkDataArray* density = pd->GetArray("density");
    vtkDataArray* id = pd->GetArray("id");
    REQUIRE(velocity);
    REQUIRE(density);
    REQUIRE(id);
    CHECK(velocity->GetDataType() == VTK_FLOAT);
    CHECK(velocity->GetNumberOfComponents() == 3);
    CHECK(density->GetDataType() == VTK_FLOAT);
    CHECK(density->GetNumberOfComponents() == 1);
    CHECK(id->GetDataType() == VTK_UNSIGNED_INT);
    CHECK(id->GetNumberOfComponents() == 1);
    CHECK(same_bits(frame.velocities, velocity));
    CHECK(same_bits(frame.densities, density));
    CHECK(same_bits(frame.ids, id));

    vtkDataArray* time = grid->GetFieldData()->GetArray("TimeValue");
    REQUIRE(time);
    CHECK(time->GetDataType() == VTK_DOUBLE);
    CHECK(time->GetNumberOfTuples() == 1);
    CHECK(time->GetComponent(0, 0) == 7.0 / 24.0);
  }

  SECTION("read_vtu gives the frame back: number from the name, time, arrays bit-exact") {
    const ParticleFrame back = read_vtu(path);
    CHECK(back.frame == 7);
    CHECK(back.time == frame.time);
    CHECK(back.size() == 1000);
    CHECK(same_bits(frame.positions, back.positions));
    CHECK(same_bits(frame.velocities, back.velocities));
    CHECK(same_bits(frame.densities, back.densities));
    CHECK(same_bits(frame.ids, back.ids));
  }
}

TEST_CASE("write_vtu overwrites an older frame file and handles an empty frame", "[io][vtu]") {
  const fs::path dir = fresh_dir("io");
  const fs::path path = dir / "run.12345.vtu";
  write_vtu(random_frame(50, 12345, 1.5), path);
  write_vtu(random_frame(0, 12345, 2.5), path);
  const ParticleFrame back = read_vtu(path);
  CHECK(back.frame == 12345);
  CHECK(back.time == 2.5);
  CHECK(back.size() == 0);
  CHECK(back.positions.empty());
  CHECK(names_in(dir) == std::vector<std::string>{"run.12345.vtu"});
}

TEST_CASE("write_vtu reports a file VTK cannot write as IoError naming the final path, silently", "[io][vtu]") {
  const fs::path dir = fresh_dir("io");
  const fs::path path = dir / "blocked.0001.vtu";
  // Occupy the temporary's name with a non-empty folder so that VTK cannot open it.
  const fs::path temp = dir / (".blocked.0001.vtu.tmp." + process_tag());
  fs::create_directories(temp / "inside");
  StderrCapture stderr_text(dir / "stderr.txt");
  try {
    write_vtu(random_frame(10, 1, 0.1), path);
    FAIL("no IoError");
  } catch (const IoError& e) {
    // The final name and the reason, in one line (the temporary is gone by then).
    CHECK(std::string(e.what()) == path.string() + ": cannot create (Is a directory)");
  }
  CHECK(stderr_text.text().empty());
  CHECK_FALSE(fs::exists(path));
}

namespace {
FrameStats stats_row(int frame, double scale = 1.0);
}  // namespace

// ---------------------------------------------------------------------------------------------
// Every writer: a write that fails part-way keeps the previous file byte for byte

TEST_CASE("a VTU write that fails part-way keeps the previous frame file intact", "[io][vtu][atomic]") {
  const fs::path dir = fresh_dir("io");
  const fs::path path = dir / "dam.0004.vtu";
  write_vtu(random_frame(500, 4, 0.25), path);
  check_failed_write_keeps_previous(path, [&] { write_vtu(random_frame(700, 4, 0.5, 99), path); });
  CHECK(read_vtu(path).size() == 500);
}

TEST_CASE("a PVD write that fails part-way keeps the previous series intact", "[io][pvd][atomic]") {
  const fs::path dir = fresh_dir("io");
  for (int f = 0; f < 2; ++f) write_vtu(random_frame(20, f, f / 30.0), dir / frame_file_name("dam", f, "vtu"));
  write_pvd(dir, "dam", 30.0);
  write_vtu(random_frame(20, 2, 2 / 30.0), dir / frame_file_name("dam", 2, "vtu"));
  check_failed_write_keeps_previous(dir / "dam.pvd", [&] { write_pvd(dir, "dam", 30.0); });
}

TEST_CASE("a stats.csv write that fails part-way keeps the previous table intact", "[io][stats][atomic]") {
  const fs::path dir = fresh_dir("io");
  StatsTable table;
  table.upsert(stats_row(0));
  table.write(dir / "stats.csv");
  table.upsert(stats_row(1));
  check_failed_write_keeps_previous(dir / "stats.csv", [&] { table.write(dir / "stats.csv"); });
  CHECK(StatsTable::load(dir / "stats.csv").rows().size() == 1);
}

TEST_CASE("a text file write that fails part-way keeps the previous file intact", "[io][atomic]") {
  const fs::path dir = fresh_dir("io");
  write_text_atomically(dir / "scene.yaml", "name: old\n# some comment of the earlier version\n");
  check_failed_write_keeps_previous(dir / "scene.yaml",
                                    [&] { write_text_atomically(dir / "scene.yaml", std::string(4096, 'x')); });
}

TEST_CASE("a checkpoint write that fails part-way keeps the previous checkpoint intact", "[io][checkpoint][atomic]") {
  const fs::path dir = fresh_dir("io");
  auto checkpoint = [](int frame, std::size_t n) {
    Checkpoint c;
    c.frame = frame;
    c.scene_hash = 0x1234;
    c.state.steps = 4u * frame;
    c.state.positions.assign(4 * n, 0.5f);
    c.state.velocities.assign(4 * n, -1.0f);
    c.state.densities.assign(n, 1000.0f);
    for (std::uint32_t i = 0; i < n; ++i) c.state.ids.push_back(i);
    c.state.next_id = static_cast<std::uint32_t>(n);
    return c;
  };
  const fs::path path = dir / "dam.0010.pbfck";
  write_checkpoint(path, checkpoint(10, 100));
  check_failed_write_keeps_previous(path, [&] { write_checkpoint(path, checkpoint(10, 300)); });
  CHECK(read_checkpoint(path).state.ids.size() == 100);
}

TEST_CASE("a checkpoint carries the whitewater exactly, and a version 3 checkpoint (before whitewater) still reads",
          "[io][checkpoint][whitewater]") {
  const fs::path dir = fresh_dir("io");
  Checkpoint c;
  c.frame = 12;
  c.scene_hash = 0xabcdef;
  c.made_by = {"device", "driver", "build"};
  c.state.steps = 480;
  c.state.positions = {0.1f, 0.2f, 0.3f, 0, 0.4f, 0.5f, 0.6f, 0};
  c.state.velocities = {1, 2, 3, 0, 4, 5, 6, 0};
  c.state.densities = {1000, 1001};
  c.state.ids = {0, 1};
  c.state.next_id = 2;
  c.state.emitted = {7, 9};
  c.state.white_positions = {0.7f, 0.8f, 0.9f, 0.25f, 0.1f, 0.1f, 0.1f, 1.5f, 0.3f, 0.2f, 0.1f, 0.0f};
  c.state.white_velocities = {0, -1, 0, 0, 0.5f, 0, 0, 1, 0, 0, 0.2f, 2};
  c.state.white_ids = {3, 8, 11};
  c.state.white_next_id = 12;
  c.state.white_dropped = 5;
  const fs::path path = dir / "w.0012.pbfck";
  write_checkpoint(path, c);
  const Checkpoint back = read_checkpoint(path);
  CHECK(back.state.white_positions == c.state.white_positions);
  CHECK(back.state.white_velocities == c.state.white_velocities);
  CHECK(back.state.white_ids == c.state.white_ids);
  CHECK(back.state.white_next_id == 12);
  CHECK(back.state.white_dropped == 5);
  CHECK(back.state.ids == c.state.ids);
  CHECK(back.state.emitted == c.state.emitted);

  // A diffuse particle without a type, or an id past the next one, is refused as corrupt content.
  Checkpoint bad = c;
  bad.state.white_velocities[3] = 0.5f;
  write_checkpoint(dir / "bad.0012.pbfck", bad);
  CHECK_THROWS_AS(read_checkpoint(dir / "bad.0012.pbfck"), CheckpointError);
  bad = c;
  bad.state.white_ids[2] = 12;
  write_checkpoint(dir / "bad.0012.pbfck", bad);
  CHECK_THROWS_AS(read_checkpoint(dir / "bad.0012.pbfck"), CheckpointError);

  // Version 3, as pbf wrote it before whitewater: no whitewater header words, no arrays.
  Checkpoint plain = c;
  plain.state.white_positions.clear();
  plain.state.white_velocities.clear();
  plain.state.white_ids.clear();
  plain.state.white_next_id = plain.state.white_dropped = 0;
  write_checkpoint(path, plain);
  std::string bytes = read_file(path);
  bytes.resize(bytes.size() - 8);  // the checksum
  const std::uint32_t three = 3;
  std::memcpy(&bytes[8], &three, 4);
  std::size_t at = 8 + 4 + 4 + 8 + 4 + 4 + 8;  // the fixed header
  for (const std::string& text : {c.made_by.device, c.made_by.driver, c.made_by.build}) at += 4 + text.size();
  at += 4 + 4 + 8 * c.state.emitted.size();  // next id, emitter count, batches
  bytes.erase(at, 12);                      // whitewater count, next id, dropped
  const std::uint64_t checksum = fnv1a64(bytes);
  bytes.append(reinterpret_cast<const char*>(&checksum), 8);
  write_text_atomically(path, bytes);
  const Checkpoint old = read_checkpoint(path);
  CHECK(old.frame == 12);
  CHECK(old.state.ids == c.state.ids);
  CHECK(old.state.positions == c.state.positions);
  CHECK(old.state.emitted == c.state.emitted);
  CHECK(old.state.white_ids.empty());
  // Version 5 is a later pbf's: refused with both versions named.
  const std::uint32_t five = 5;
  std::memcpy(&bytes[8], &five, 4);
  bytes.resize(bytes.size() - 8);
  const std::uint64_t checksum5 = fnv1a64(bytes);
  bytes.append(reinterpret_cast<const char*>(&checksum5), 8);
  write_text_atomically(path, bytes);
  try {
    read_checkpoint(path);
    FAIL("version 5 was read");
  } catch (const CheckpointError& e) {
    CHECK(std::string(e.what()).find("checkpoint version 5, this pbf reads versions 3 to 4") != std::string::npos);
  }
}

TEST_CASE("write_vtu rejects a frame whose arrays disagree in size", "[io][vtu]") {
  const fs::path dir = fresh_dir("io");
  ParticleFrame frame = random_frame(10, 1, 0.1);
  frame.densities.pop_back();
  CHECK_THROWS_AS(write_vtu(frame, dir / "bad.0001.vtu"), std::invalid_argument);
  CHECK(names_in(dir).empty());
}

TEST_CASE("StderrCapture, used below, sees what is printed on stderr", "[io][vtu]") {
  const fs::path dir = fresh_dir("io");
  StderrCapture capture(dir / "stderr.txt");
  std::cerr << "seen";
  CHECK(capture.text() == "seen");
}

TEST_CASE("read_vtu turns unreadable files into IoError naming the file, silently", "[io][vtu]") {
  const fs::path dir = fresh_dir("io");
  write_vtu(random_frame(2000, 3, 0.125), dir / "good.0003.vtu");
  const std::string good = read_file(dir / "good.0003.vtu");

  fs::path path;
  SECTION("missing") { path = dir / "missing.0001.vtu"; }
  SECTION("empty") {
    path = dir / "empty.0001.vtu";
    write_file(path, "");
  }
  SECTION("not XML") {
    path = dir / "junk.0001.vtu";
    write_file(path, "this is not a VTU file\n");
  }
  SECTION("truncated in the appended data") {
    path = dir / "truncated.0001.vtu";
    write_file(path, good.substr(0, good.size() * 2 / 3));
  }
  SECTION("truncated after the last data block") {
    path = dir / "end_cut.0001.vtu";
    write_file(path, good.substr(0, good.size() - 10));
  }
  SECTION("truncated in the XML header") {
    path = dir / "cut.0001.vtu";
    write_file(path, good.substr(0, good.find("<PointData")));
  }
  SECTION("lacks the id array") {
    path = dir / "no_ids.0001.vtu";
    vtkNew<vtkPoints> points;
    points->InsertNextPoint(0, 0, 0);
    vtkNew<vtkFloatArray> velocity;
    velocity->SetName("velocity");
    velocity->SetNumberOfComponents(3);
    velocity->InsertNextTuple3(1, 2, 3);
    vtkNew<vtkFloatArray> density;
    density->SetName("density");
    density->InsertNextValue(1000);
    vtkNew<vtkUnstructuredGrid> grid;
    grid->SetPoints(points);
    grid->GetPointData()->AddArray(velocity);
    grid->GetPointData()->AddArray(density);
    vtkNew<vtkXMLUnstructuredGridWriter> writer;
    writer->SetInputData(grid);
    writer->SetFileName(path.c_str());
    REQUIRE(writer->Write() == 1);
  }

  StderrCapture stderr_text(dir / "stderr.txt");
  try {
    read_vtu(path);
    FAIL("no IoError for " << path);
  } catch (const IoError& e) {
    INFO(e.what());
    CHECK_THAT(e.what(), Catch::StartsWith(path.string() + ": cannot read VTU ("));
    CHECK_THAT(e.what(), !Catch::Contains("ERROR: In") && !Catch::Contains("(0x"));  // VTK's source prefix
  }
  CHECK(stderr_text.text().empty());
}

// ---------------------------------------------------------------------------------------------
// PVD

namespace {

/// The DataSet elements of a PVD, parsed by VTK's own XML parser.
struct PvdEntry {
  double timestep;
  std::string file;
};

std::vector<PvdEntry> parse_pvd(const fs::path& path) {
  vtkNew<vtkXMLDataParser> parser;
  parser->SetFileName(path.c_str());
  REQUIRE(parser->Parse() == 1);
  vtkXMLDataElement* root = parser->GetRootElement();
  REQUIRE(root);
  CHECK(std::string(root->GetName()) == "VTKFile");
  CHECK(std::string(root->GetAttribute("type")) == "Collection");
  vtkXMLDataElement* collection = root->FindNestedElementWithName("Collection");
  REQUIRE(collection);
  std::vector<PvdEntry> entries;
  for (int i = 0; i < collection->GetNumberOfNestedElements(); ++i) {
    vtkXMLDataElement* data_set = collection->GetNestedElement(i);
    CHECK(std::string(data_set->GetName()) == "DataSet");
    CHECK(std::string(data_set->GetAttribute("part")) == "0");
    double timestep = -1;
    CHECK(data_set->GetScalarAttribute("timestep", timestep) == 1);
    entries.push_back({timestep, data_set->GetAttribute("file")});
  }
  return entries;
}

}  // namespace

TEST_CASE("write_ply writes binary PLY in particle order that VTK's PLY reader and read_ply read back", "[io][ply]") {
  const fs::path dir = fresh_dir("io");
  const ParticleFrame frame = random_frame(1000, 7, 7.0 / 24.0);
  const fs::path path = dir / "dam_break.0007.ply";
  write_ply(frame, path);
  CHECK(names_in(dir) == std::vector<std::string>{"dam_break.0007.ply"});

  SECTION("header: binary little-endian, one vertex element of 8 properties, frame and time comments") {
    const std::string text = read_file(path);
    const std::size_t end = text.find("end_header\n");
    REQUIRE(end != std::string::npos);
    const std::string header = text.substr(0, end);
    CHECK_THAT(header, Catch::StartsWith("ply\nformat binary_little_endian 1.0\n"));
    CHECK_THAT(header, Catch::Contains("comment frame 7\n"));
    CHECK_THAT(header, Catch::Contains("element vertex 1000\n"
                                       "property float x\nproperty float y\nproperty float z\n"
                                       "property float vx\nproperty float vy\nproperty float vz\n"
                                       "property float density\nproperty uint id\n"));
    CHECK(text.size() == end + std::strlen("end_header\n") + 1000 * 32);  // 32 bytes per particle, no faces
  }

  SECTION("vtkPLYReader sees the points in particle order, bit-exact, and the comments") {
    vtkNew<vtkPLYReader> reader;
    reader->SetFileName(path.c_str());
    reader->Update();
    vtkPolyData* points = reader->GetOutput();
    REQUIRE(points->GetNumberOfPoints() == 1000);
    CHECK(points->GetPoints()->GetData()->GetDataType() == VTK_FLOAT);
    CHECK(same_bits(frame.positions, points->GetPoints()->GetData()));
    bool has_time = false;
    for (vtkIdType i = 0; i < reader->GetComments()->GetNumberOfValues(); ++i)
      has_time = has_time || reader->GetComments()->GetValue(i) == "time 0.2916666666666667";  // 7/24, round trip
    CHECK(has_time);
  }

  SECTION("read_ply gives the frame back bit for bit") {
    const ParticleFrame back = read_ply(path);
    CHECK(back.frame == 7);
    CHECK(back.time == 7.0 / 24.0);
    CHECK(same_bits(frame.positions, back.positions));
    CHECK(same_bits(frame.velocities, back.velocities));
    CHECK(same_bits(frame.densities, back.densities));
    CHECK(back.ids == frame.ids);
  }

  SECTION("identical frames give identical bytes; an empty frame is a valid file") {
    write_ply(frame, dir / "again.0007.ply");
    CHECK(read_file(path) == read_file(dir / "again.0007.ply"));
    write_ply(random_frame(0, 3, 0.1), dir / "empty.0003.ply");
    CHECK(read_ply(dir / "empty.0003.ply").size() == 0);
  }
}

TEST_CASE("read_ply refuses truncated and foreign PLY files, naming the file", "[io][ply]") {
  const fs::path dir = fresh_dir("io");
  write_ply(random_frame(100, 1, 0.1), dir / "good.0001.ply");
  const std::string good = read_file(dir / "good.0001.ply");
  const fs::path path = dir / "bad.0001.ply";
  std::string expected;
  SECTION("missing") { expected = "No such file"; }
  SECTION("truncated body") {
    write_file(path, good.substr(0, good.size() - 5));
    expected = "truncated: 100 vertices announced, 99 present";
  }
  SECTION("truncated header") {
    write_file(path, good.substr(0, 40));
    expected = "no end_header";
  }
  SECTION("ascii PLY") {
    write_file(path, "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n");
    expected = "expected format binary_little_endian 1.0";
  }
  SECTION("other properties") {
    write_file(path, "ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\n"
                     "property float y\nproperty float z\nproperty uchar red\nend_header\n");
    expected = "expected pbf's vertex properties";
  }
  try {
    read_ply(path);
    FAIL("no IoError");
  } catch (const IoError& e) {
    CHECK_THAT(e.what(), Catch::StartsWith(path.string() + ": cannot read PLY ("));
    CHECK_THAT(e.what(), Catch::Contains(expected));
  }
}

TEST_CASE("write_ply rejects a frame whose arrays disagree in size", "[io][ply]") {
  const fs::path dir = fresh_dir("io");
  ParticleFrame frame = random_frame(10, 1, 0.1);
  frame.velocities.pop_back();
  CHECK_THROWS_AS(write_ply(frame, dir / "bad.0001.ply"), std::invalid_argument);
  CHECK(names_in(dir).empty());
}

TEST_CASE("write_pvd lists every frame file of the run with its time", "[io][pvd]") {
  const fs::path dir = fresh_dir("io");
  const double fps = 24.0;
  std::vector<ParticleFrame> frames;
  for (int f = 0; f < 3; ++f) {
    frames.push_back(random_frame(100 + 10 * f, f, f / fps, 777 + f));
    write_vtu(frames.back(), dir / frame_file_name("dam", f, "vtu"));
  }
  for (const char* unrelated : {"other.0001.vtu", "dam.0001.vtp", ".dam.0003.vtu.tmp.99", "dam.pvd.bak"}) {
    write_file(dir / unrelated, "");
  }
  write_pvd(dir, "dam", fps);

  const std::vector<PvdEntry> entries = parse_pvd(dir / "dam.pvd");
  REQUIRE(entries.size() == 3);
  for (int f = 0; f < 3; ++f) {
    INFO("frame " << f);
    CHECK(entries[f].timestep == f / fps);  // exact: written with round-trip precision
    CHECK(entries[f].file == frame_file_name("dam", f, "vtu"));  // relative to the PVD
    vtkSmartPointer<vtkUnstructuredGrid> grid = read_with_vtk(dir / entries[f].file);
    REQUIRE(grid->GetNumberOfPoints() == static_cast<vtkIdType>(frames[f].size()));
    CHECK(same_bits(frames[f].ids, grid->GetPointData()->GetArray("id")));
    CHECK(grid->GetFieldData()->GetArray("TimeValue")->GetComponent(0, 0) == entries[f].timestep);
  }

  SECTION("rewriting after another frame adds it; no temporary is left") {
    write_vtu(random_frame(5, 3, 3 / fps), dir / frame_file_name("dam", 3, "vtu"));
    write_pvd(dir, "dam", fps);
    const std::vector<PvdEntry> more = parse_pvd(dir / "dam.pvd");
    REQUIRE(more.size() == 4);
    CHECK(more[3].timestep == 3 / fps);
    const std::string our_temp_suffix = ".tmp." + process_tag();
    for (const std::string& name : names_in(dir)) {
      CHECK_FALSE(Catch::endsWith(name, our_temp_suffix));
    }
  }
}

TEST_CASE("write_pvd of a folder without frames is a valid empty collection", "[io][pvd]") {
  const fs::path dir = fresh_dir("io");
  write_pvd(dir / "particles", "dam", 30.0);
  CHECK(parse_pvd(dir / "particles/dam.pvd").empty());
  CHECK_THROWS_AS(write_pvd(dir, "dam", 0.0), IoError);
}

// ---------------------------------------------------------------------------------------------
// stats.csv

namespace {

FrameStats stats_row(int frame, double scale) {
  FrameStats row;
  row.frame = frame;
  row.time = frame / 24.0;
  row.particles = 123456789012ull;
  row.density_error = 0.123456789 * scale;
  row.max_speed = 3.25 * scale;
  row.kinetic_energy = 1.0e-7 * scale;
  row.potential_energy = -2.5;
  row.substeps = 6;
  row.iterations_mean = 3.5;
  row.iterations_max = 9;
  row.solve_error = 0.75;
  row.seconds = 12.5;
  return row;
}

}  // namespace

TEST_CASE("StatsTable round trips through stats.csv", "[io][stats]") {
  const fs::path dir = fresh_dir("io");
  const fs::path path = dir / "stats.csv";
  CHECK(StatsTable::load(path).rows().empty());

  StatsTable table;
  table.upsert(stats_row(2));
  table.upsert(stats_row(0));
  table.upsert(stats_row(1));
  table.write(path);

  const std::string text = read_file(path);
  CHECK(text.substr(0, text.find('\n')) == "frame,time,particles,density_error,max_speed,kinetic_energy,potential_energy,substeps,iterations_mean,iterations_max,solve_error,seconds");
  CHECK_THAT(text, Catch::Contains("\n1,0.0416666667,123456789012,0.123456789,3.25,1e-07,-2.5,6,3.5,9,0.75,12.5\n"));

  const StatsTable back = StatsTable::load(path);
  REQUIRE(back.rows().size() == 3);
  for (int f = 0; f < 3; ++f) {
    const FrameStats& row = back.rows()[f];
    CHECK(row.frame == f);
    CHECK(row.time == Approx(f / 24.0).epsilon(1e-9));
    CHECK(row.particles == 123456789012ull);
    CHECK(row.density_error == 0.123456789);
    CHECK(row.max_speed == 3.25);
    CHECK(row.kinetic_energy == 1.0e-7);
    CHECK(row.potential_energy == -2.5);
    CHECK(row.substeps == 6);
    CHECK(row.iterations_mean == 3.5);
    CHECK(row.iterations_max == 9);
    CHECK(row.solve_error == 0.75);
    CHECK(row.seconds == 12.5);
  }
  back.write(dir / "again.csv");
  CHECK(read_file(dir / "again.csv") == text);  // stable: load + write changes nothing
  CHECK(names_in(dir) == std::vector<std::string>{"again.csv", "stats.csv"});
}

TEST_CASE("StatsTable upsert keeps frames ordered and replaces, erase_after drops later frames", "[io][stats]") {
  StatsTable table;
  for (int f : {5, 1, 3, 9, 7}) table.upsert(stats_row(f));
  table.upsert(stats_row(3, 2.0));

  std::vector<int> frames;
  for (const FrameStats& row : table.rows()) frames.push_back(row.frame);
  CHECK(frames == std::vector<int>{1, 3, 5, 7, 9});
  CHECK(table.rows()[1].max_speed == 6.5);

  table.erase_after(5);
  frames.clear();
  for (const FrameStats& row : table.rows()) frames.push_back(row.frame);
  CHECK(frames == std::vector<int>{1, 3, 5});
  table.erase_after(-1);
  CHECK(table.rows().empty());
}

TEST_CASE("StatsTable::load names the line of a malformed file", "[io][stats]") {
  const fs::path dir = fresh_dir("io");
  const fs::path path = dir / "stats.csv";
  const std::string header = "frame,time,particles,density_error,max_speed,kinetic_energy,potential_energy,substeps,iterations_mean,iterations_max,solve_error,seconds\n";
  const std::string good = "0,0,10,0.5,1,2,-4,3,5.5,7,0.9,3\n";

  SECTION("a short row") {
    write_file(path, header + good + "1,0.04,10,0.5,1\n");
    CHECK_THROWS_WITH(StatsTable::load(path), Catch::StartsWith(path.string() + ":3: "));
  }
  SECTION("a word where a number belongs") {
    write_file(path, header + good + good + "3,0.1,ten,0.5,1,2,-4,3,5.5,7,0.9,3\n");
    CHECK_THROWS_WITH(StatsTable::load(path), Catch::StartsWith(path.string() + ":4: "));
  }
  SECTION("another header") {
    write_file(path, "frame;time\n" + good);
    CHECK_THROWS_WITH(StatsTable::load(path), Catch::StartsWith(path.string() + ":1: "));
  }
  SECTION("CRLF line ends and blank lines are fine") {
    write_file(path, "frame,time,particles,density_error,max_speed,kinetic_energy,potential_energy,substeps,iterations_mean,iterations_max,solve_error,seconds\r\n0,0,10,0.5,1,2,-4,3,5.5,7,0.9,3\r\n\n");
    CHECK(StatsTable::load(path).rows().size() == 1);
  }
}

// ---------------------------------------------------------------------------------------------
// Measurement, not a test: run with `test_io [.bench]`.

TEST_CASE("write_vtu of 100,000 particles: time and size", "[.bench]") {
  const fs::path dir = fresh_dir("io");
  const ParticleFrame frame = random_frame(100000, 1, 1.0 / 24.0);
  const fs::path path = dir / "bench.0001.vtu";
  write_vtu(frame, path);  // warm up
  const int repeats = 5;
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < repeats; ++i) write_vtu(frame, path);
  const std::chrono::duration<double, std::milli> elapsed = std::chrono::steady_clock::now() - start;
  const auto read_start = std::chrono::steady_clock::now();
  const ParticleFrame back = read_vtu(path);
  const std::chrono::duration<double, std::milli> read_elapsed = std::chrono::steady_clock::now() - read_start;
  std::cout << "write_vtu 100000 particles: " << elapsed.count() / repeats << " ms per frame, "
            << fs::file_size(path) << " bytes (raw arrays " << 100000 * 32 << " bytes); read_vtu "
            << read_elapsed.count() << " ms\n";
  CHECK(back.size() == 100000);
}

TEST_CASE("every writer reports a failed write in one line with the final file and the reason", "[io][limits]") {
  const fs::path dir = fresh_dir("io");
  const ParticleFrame frame = random_frame(2000, 3, 0.1);  // a VTU of about 60 KB
  Checkpoint checkpoint;
  checkpoint.frame = 3;
  checkpoint.state.positions.assign(4 * 2000, 0.5f);
  checkpoint.state.velocities.assign(4 * 2000, 0.f);
  checkpoint.state.densities.assign(2000, 1000.f);
  checkpoint.state.ids.resize(2000);
  std::iota(checkpoint.state.ids.begin(), checkpoint.state.ids.end(), 0u);
  checkpoint.state.next_id = 2000;
  StatsTable stats;
  for (int f = 0; f < 2000; ++f) stats.upsert(FrameStats{f, f / 30.0, 2000, 0.1, 1.0, 2.0, 0.01});
  const std::pair<std::string, std::function<void(const fs::path&)>> writers[] = {
      {"c.0003.vtu", [&](const fs::path& p) { write_vtu(frame, p); }},
      {"c.0003.pbfck", [&](const fs::path& p) { write_checkpoint(p, checkpoint); }},
      {"stats.csv", [&](const fs::path& p) { stats.write(p); }},
      {"scene.yaml", [&](const fs::path& p) { write_text_atomically(p, std::string(100000, '#')); }},
  };
  for (const auto& [name, write] : writers) {
    const fs::path path = dir / name;
    std::string message;
    {
      // Writes past 16 KiB fail as on a full disk (EFBIG, "File too large", by the same path).
      test::FileSizeLimit limit(16384);
      try {
        write(path);
      } catch (const IoError& e) {
        message = e.what();
      }
    }
    INFO(name << ": " << message);
    CHECK(message == path.string() + ": cannot write (File too large)");
    CHECK_FALSE(fs::exists(path));
    CHECK(names_in(dir).empty());  // no temporary left either
  }
}

TEST_CASE("a VTU header claiming more points than the file can hold is refused before VTK allocates", "[io][limits]") {
  const fs::path dir = fresh_dir("io");
  const fs::path path = dir / "claim.0001.vtu";
  write_vtu(random_frame(100, 1, 0.1), path);
  std::string bytes = read_file(path);
  const std::string count = "NumberOfPoints=\"100\"";
  REQUIRE(bytes.find(count) != std::string::npos);
  bytes.replace(bytes.find(count), count.size(), "NumberOfPoints=\"2000000000\"");
  std::ofstream(path, std::ios::binary) << bytes;
  const auto start = std::chrono::steady_clock::now();
  try {
    read_vtu(path);
    FAIL("read a VTU of 2e9 points from " << bytes.size() << " bytes");
  } catch (const IoError& e) {
    CHECK(std::string(e.what()) == path.string() + ": cannot read VTU (the header claims 2000000000 points and 100 "
                                                   "cells, more than a file of " +
                                       std::to_string(bytes.size()) + " bytes can hold)");
  }
  CHECK(std::chrono::steady_clock::now() - start < std::chrono::seconds(2));
}

TEST_CASE("stats.csv that is a FIFO or a device is refused, not read", "[io][limits]") {
  const fs::path dir = fresh_dir("io");
  const fs::path fifo = dir / "stats.csv";
  REQUIRE(::mkfifo(fifo.c_str(), 0644) == 0);
  // Were the FIFO opened, this writer would release it (after 3 s) so the test ends either way.
  std::thread release([&] {
    std::this_thread::sleep_for(std::chrono::seconds(3));
    const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
    if (fd >= 0) ::close(fd);
  });
  const auto start = std::chrono::steady_clock::now();
  CHECK_THROWS_WITH(StatsTable::load(fifo), fifo.string() + ": cannot read stats table (not a regular file)");
  CHECK(std::chrono::steady_clock::now() - start < std::chrono::seconds(2));
  release.join();
  CHECK_THROWS_WITH(StatsTable::load("/dev/zero"), "/dev/zero: cannot read stats table (not a regular file)");
}

TEST_CASE("the longest scene name leaves room for every file named after it", "[io][limits]") {
  const fs::path dir = fresh_dir("io");
  // 128 characters (the loader's limit), the widest frame number (frames <= 1000000) and the
  // longest extension; the temporary beside it is longer still, and must fit NAME_MAX too.
  const std::string name(128, 'n');
  const fs::path path = dir / frame_file_name(name, 1000000, "pbfck");
  CHECK_NOTHROW(write_text_atomically(path, "x"));
  CHECK(fs::exists(path));
}
