/// @file vtu.cpp
/// @brief Particle frames as VTK XML unstructured grids (.vtu), written and read with VTK.
///
/// Layout: float32 points, one VTK_VERTEX cell per point (ParaView's default Surface
/// representation then shows the particles), point data `velocity` (3 x float32), `density`
/// (float32) and `id` (uint32), field data `TimeValue` (float64, ParaView's name for the time
/// of a data set). Appended raw binary, zlib-compressed, UInt64 block headers so frames over
/// 4 GiB stay valid. VTK's messages are caught by an observer and become IoError text.
#include <vtkCellArray.h>
#include <vtkCommand.h>
#include <vtkDataCompressor.h>
#include <vtkDoubleArray.h>
#include <vtkErrorCode.h>
#include <vtkExecutive.h>
#include <vtkFieldData.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkNew.h>
#include <vtkObjectFactory.h>
#include <vtkLogger.h>
#include <vtkOutputWindow.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkSmartPointer.h>
#include <vtkTypeUInt32Array.h>
#include <vtkUnsignedIntArray.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <numeric>
#include <stdexcept>
#include <system_error>

#include "pbf/io.hpp"
#include "pbf/memory.hpp"

namespace pbf {
namespace {

const char* const kTimeValue = "TimeValue";

// ---------------------------------------------------------------------------------------------
// VTK messages -> text

/// Observes VTK objects so that their error and warning events are recorded here instead of
/// being printed by vtkOutputWindow. Errors make the operation fail; warnings are dropped.
class VtkMessageLog : public vtkCommand {
 public:
  static VtkMessageLog* New() { return new VtkMessageLog; }

  void watch(vtkObject* object) {
    if (!object) return;
    object->AddObserver(vtkCommand::ErrorEvent, this);
    object->AddObserver(vtkCommand::WarningEvent, this);
  }

  void Execute(vtkObject*, unsigned long event, void* call_data) override {
    if (event != vtkCommand::ErrorEvent || !call_data) return;
    errors_.push_back(without_source_prefix(static_cast<const char*>(call_data)));
  }

  bool has_errors() const { return !errors_.empty(); }
  /// The first error that says what went wrong: the executive's "Algorithm ... returned failure
  /// for request" (followed by a dump of the request) only says that something did.
  std::string first_error() const {
    for (const std::string& e : errors_)
      if (!is_pipeline_failure(e)) return e;
    return "VTK's pipeline reported a failure without a reason";
  }

 private:
  static bool is_pipeline_failure(const std::string& e) {
    return e.rfind("Algorithm ", 0) == 0 && e.find("returned failure for request") != std::string::npos;
  }

  /// VTK messages read "ERROR: In <source>, line <n>\nvtkClassName (0x55d0...): text\n\n";
  /// keep the text's first line (what follows is a dump of VTK objects).
  static std::string without_source_prefix(std::string message) {
    const auto newline = message.find('\n');
    if (message.rfind("ERROR: In ", 0) == 0 && newline != std::string::npos) message.erase(0, newline + 1);
    const auto colon = message.find("): ");
    if (message.rfind("vtk", 0) == 0 && colon != std::string::npos) message.erase(0, colon + 3);
    const auto end = message.find('\n');
    if (end != std::string::npos) message.erase(end);
    message.erase(std::remove(message.begin(), message.end(), '\033'), message.end());
    while (!message.empty() && std::isspace(static_cast<unsigned char>(message.back()))) message.pop_back();
    return message;
  }

  std::vector<std::string> errors_;
};

/// VTK prints what no observer caught through its output window: to the terminal, over several
/// lines, in colour. This window prints nothing and keeps the last such message (one line) for
/// the error being built on this thread.
class QuietOutputWindow : public vtkOutputWindow {
 public:
  static QuietOutputWindow* New();
  vtkTypeMacro(QuietOutputWindow, vtkOutputWindow);
  void DisplayText(const char* text) override { last_message() = one_line(text ? text : ""); }

  static std::string& last_message() {
    thread_local std::string message;
    return message;
  }

 private:
  /// "ERROR: In file, line n\nvtkClass (0x...): text\n\n" -> "text", further lines joined by "; ".
  static std::string one_line(std::string text) {
    if (text.rfind("ERROR: In ", 0) == 0 || text.rfind("Warning: In ", 0) == 0) {
      const auto newline = text.find('\n');
      text.erase(0, newline == std::string::npos ? text.size() : newline + 1);
    }
    const auto colon = text.find("): ");
    if (text.rfind("vtk", 0) == 0 && colon != std::string::npos) text.erase(0, colon + 3);
    std::string out;
    for (char c : text) {
      if (c == '\n' || c == '\r') {
        if (!out.empty() && out.back() != ' ') out += "; ";
      } else if (c != '\033') {
        out += c;
      }
    }
    while (!out.empty() && (out.back() == ' ' || out.back() == ';')) out.pop_back();
    return out;
  }
};
vtkStandardNewMacro(QuietOutputWindow);

void install_quiet_output_window() {
  static const bool installed = [] {
    vtkNew<QuietOutputWindow> window;
    vtkOutputWindow::SetInstance(window);
    // VTK's logger also prints every error to stderr itself (timestamped, in colour), before and
    // besides the output window: pbf reports the failure in its own words instead.
    vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
    return true;
  }();
  (void)installed;
  QuietOutputWindow::last_message().clear();
}

/// Why VTK failed: its first error message, else what its output window last showed, else the
/// name of its error code.
std::string vtk_reason(const VtkMessageLog& log, unsigned long error_code) {
  if (log.has_errors()) return log.first_error();
  if (!QuietOutputWindow::last_message().empty()) return QuietOutputWindow::last_message();
  const char* name = vtkErrorCode::GetStringFromErrorCode(error_code);
  if (error_code != vtkErrorCode::NoError && name && *name) return name;
  return "VTK reported failure without a message";
}

// ---------------------------------------------------------------------------------------------
// Frame -> grid

/// A VTK array viewing values without copying: the writer only reads it, and the frame outlives
/// the grid (save = 1: VTK never frees the buffer).
template <class Array, class T>
vtkSmartPointer<Array> view_array(const std::vector<T>& values, int components, const char* name) {
  auto array = vtkSmartPointer<Array>::New();
  array->SetName(name);
  array->SetNumberOfComponents(components);
  array->SetArray(const_cast<T*>(values.data()), static_cast<vtkIdType>(values.size()), 1);
  return array;
}

/// One VTK_VERTEX cell per point, cell i holding point i.
vtkSmartPointer<vtkCellArray> vertex_cells(vtkIdType count) {
  vtkNew<vtkIdTypeArray> connectivity;
  connectivity->SetNumberOfValues(count);
  std::iota(connectivity->GetPointer(0), connectivity->GetPointer(0) + count, vtkIdType{0});
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  cells->SetData(1, connectivity);
  return cells;
}

void check_sizes(const ParticleFrame& frame) {
  const std::size_t n = frame.size();
  if (frame.positions.size() != 3 * n || frame.velocities.size() != 3 * n || frame.densities.size() != n) {
    throw std::invalid_argument("write_vtu: frame " + std::to_string(frame.frame) +
                                " has arrays of inconsistent sizes");
  }
}

/// Vertex cells at `positions` (3 floats a point) with field data TimeValue = time; the caller
/// adds the point data.
vtkSmartPointer<vtkUnstructuredGrid> point_cloud(const std::vector<float>& positions, double time_value) {
  vtkNew<vtkPoints> points;
  points->SetData(view_array<vtkFloatArray>(positions, 3, "Points"));
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  grid->SetPoints(points);
  grid->SetCells(VTK_VERTEX, vertex_cells(static_cast<vtkIdType>(positions.size() / 3)));
  vtkNew<vtkDoubleArray> time;
  time->SetName(kTimeValue);
  time->InsertNextValue(time_value);
  grid->GetFieldData()->AddArray(time);
  return grid;
}

vtkSmartPointer<vtkUnstructuredGrid> grid_of(const ParticleFrame& frame) {
  check_sizes(frame);
  vtkSmartPointer<vtkUnstructuredGrid> grid = point_cloud(frame.positions, frame.time);
  grid->GetPointData()->AddArray(view_array<vtkFloatArray>(frame.velocities, 3, "velocity"));
  grid->GetPointData()->AddArray(view_array<vtkFloatArray>(frame.densities, 1, "density"));
  grid->GetPointData()->AddArray(view_array<vtkTypeUInt32Array>(frame.ids, 1, "id"));
  return grid;
}

/// The grid as VTU bytes, serialised in memory: the file itself is written by
/// write_text_atomically, so a full disk reads "No space left on device" like every other file.
std::string vtu_bytes(vtkUnstructuredGrid* grid, const fs::path& final_path) {
  install_quiet_output_window();
  vtkNew<VtkMessageLog> log;
  vtkNew<vtkXMLUnstructuredGridWriter> writer;
  log->watch(writer);
  log->watch(writer->GetExecutive());
  writer->SetInputData(grid);
  writer->WriteToOutputStringOn();
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();  // raw bytes, not base64
  writer->SetHeaderTypeToUInt64();
  writer->SetCompressorTypeToZLib();
  // Float mantissas barely compress: level 1 is ~30% faster than VTK's default 5 on particle
  // data and the file only 0.2% larger; the integer arrays (ids, cells) shrink well at any level.
  writer->SetCompressionLevel(1);
  log->watch(writer->GetCompressor());

  const int ok = writer->Write();
  if (!ok || log->has_errors() || writer->GetErrorCode() != vtkErrorCode::NoError) {
    throw IoError(final_path.string() + ": cannot write VTU (" + vtk_reason(*log, writer->GetErrorCode()) + ")");
  }
  return writer->GetOutputString();
}

// ---------------------------------------------------------------------------------------------
// Grid -> frame

/// "dam_break.0007.vtu" -> 7; 0 when the name does not end in .<digits>.vtu.
int frame_number_from_name(const fs::path& path) {
  const std::string number = path.stem().extension().string();  // ".0007"
  if (number.size() < 2 || number.size() > 10) return 0;
  for (std::size_t i = 1; i < number.size(); ++i) {
    if (number[i] < '0' || number[i] > '9') return 0;
  }
  return std::stoi(number.substr(1));
}

[[noreturn]] void throw_unreadable(const fs::path& path, const std::string& why) {
  throw IoError(path.string() + ": cannot read VTU (" + why + ")");
}

/// zlib compresses at most about 1032:1, and a point's coordinates take at least 3 bytes before
/// compression (a cell's connectivity, offset and type as many): a header claiming more points or
/// cells than that is lying. What passes must also fit this machine's memory as VTK reads it
/// (its arrays and the frame's copy: 64 bytes a point, 17 a cell), before anything is allocated.
void check_counts_fit(const fs::path& path, vtkIdType points, vtkIdType cells) {
  std::error_code ec;
  const double file_bytes = static_cast<double>(fs::file_size(path, ec));
  if (ec) throw_unreadable(path, ec.message());
  const double most = (file_bytes * 1032.0 + 4096.0) / 3.0;
  auto count_text = [](const char* what, vtkIdType n) { return std::to_string(n) + " " + what; };
  if (points < 0 || cells < 0) throw_unreadable(path, "negative point or cell count in the header");
  if (static_cast<double>(points) > most || static_cast<double>(cells) > most)
    throw_unreadable(path, "the header claims " + count_text("points", points) + " and " +
                               count_text("cells", cells) + ", more than a file of " +
                               std::to_string(static_cast<std::uint64_t>(file_bytes)) + " bytes can hold");
  const double need = static_cast<double>(points) * 64.0 + static_cast<double>(cells) * 17.0;
  const std::uint64_t available = host_memory_bytes();
  if (need > static_cast<double>(available))
    throw_unreadable(path, count_text("points", points) + " need about " + format_bytes(need) +
                               ", more than this machine's memory (" + format_bytes(static_cast<double>(available)) +
                               ")");
}

/// A VTU ends with its closing tag; any truncation, even one that leaves every data block
/// whole, loses it.
bool ends_with_closing_tag(const fs::path& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  const std::streamoff size = in.tellg();
  const std::streamoff tail = std::min<std::streamoff>(size, 64);
  std::string end(static_cast<std::size_t>(tail), '\0');
  in.seekg(size - tail);
  in.read(end.data(), tail);
  return in && end.find("</VTKFile>") != std::string::npos;
}

vtkDataArray* required_array(vtkDataArray* array, int components, const char* name, const fs::path& path) {
  if (!array) throw_unreadable(path, std::string("no point array '") + name + "'");
  if (array->GetNumberOfComponents() != components) {
    throw_unreadable(path, std::string("point array '") + name + "' has " +
                               std::to_string(array->GetNumberOfComponents()) + " components, expected " +
                               std::to_string(components));
  }
  return array;
}

/// Copies a float32 array in one block; other value types (a VTU from another program) convert.
std::vector<float> floats_of(vtkDataArray* array) {
  std::vector<float> out(static_cast<std::size_t>(array->GetNumberOfValues()));
  if (auto* f = vtkFloatArray::FastDownCast(array)) {
    std::memcpy(out.data(), f->GetPointer(0), out.size() * sizeof(float));
    return out;
  }
  const int comps = array->GetNumberOfComponents();
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i] = static_cast<float>(array->GetComponent(static_cast<vtkIdType>(i) / comps, static_cast<int>(i) % comps));
  }
  return out;
}

std::vector<uint32_t> ids_of(vtkDataArray* array, const fs::path& path) {
  std::vector<uint32_t> out(static_cast<std::size_t>(array->GetNumberOfValues()));
  if (auto* u = vtkUnsignedIntArray::FastDownCast(array)) {
    std::memcpy(out.data(), u->GetPointer(0), out.size() * sizeof(uint32_t));
    return out;
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double id = array->GetComponent(static_cast<vtkIdType>(i), 0);
    if (!(id >= 0 && id <= 4294967295.0) || id != static_cast<double>(static_cast<uint32_t>(id))) {
      throw_unreadable(path, "point array 'id' holds " + std::to_string(id) + ", not a 32-bit particle id");
    }
    out[i] = static_cast<uint32_t>(id);
  }
  return out;
}

double time_value_of(vtkUnstructuredGrid* grid) {
  vtkDataArray* time = grid->GetFieldData() ? grid->GetFieldData()->GetArray(kTimeValue) : nullptr;
  return time && time->GetNumberOfTuples() > 0 ? time->GetComponent(0, 0) : 0.0;
}

ParticleFrame frame_of(vtkUnstructuredGrid* grid, const fs::path& path) {
  ParticleFrame frame;
  frame.frame = frame_number_from_name(path);
  frame.time = time_value_of(grid);
  if (grid->GetNumberOfPoints() == 0) return frame;  // VTK gives no point arrays for an empty grid

  vtkPointData* pd = grid->GetPointData();
  frame.positions = floats_of(grid->GetPoints()->GetData());
  frame.velocities = floats_of(required_array(pd->GetArray("velocity"), 3, "velocity", path));
  frame.densities = floats_of(required_array(pd->GetArray("density"), 1, "density", path));
  frame.ids = ids_of(required_array(pd->GetArray("id"), 1, "id", path), path);
  return frame;
}

}  // namespace

void write_vtu(const ParticleFrame& frame, const fs::path& path) {
  const vtkSmartPointer<vtkUnstructuredGrid> grid = grid_of(frame);
  write_text_atomically(path, vtu_bytes(grid, path));
}

void write_whitewater_vtu(const WhitewaterFrame& frame, const fs::path& path) {
  const std::size_t n = frame.size();
  if (frame.positions.size() != 3 * n || frame.velocities.size() != 3 * n || frame.types.size() != n ||
      frame.ages.size() != n)
    throw std::invalid_argument(path.string() + ": cannot write VTU (the whitewater frame's arrays disagree in size)");
  vtkSmartPointer<vtkUnstructuredGrid> grid = point_cloud(frame.positions, frame.time);
  grid->GetPointData()->AddArray(view_array<vtkFloatArray>(frame.velocities, 3, "velocity"));
  grid->GetPointData()->AddArray(view_array<vtkUnsignedCharArray>(frame.types, 1, "type"));
  grid->GetPointData()->AddArray(view_array<vtkFloatArray>(frame.ages, 1, "age"));
  grid->GetPointData()->AddArray(view_array<vtkTypeUInt32Array>(frame.ids, 1, "id"));
  write_text_atomically(path, vtu_bytes(grid, path));
}

ParticleFrame read_vtu(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    throw_unreadable(path, fs::exists(path, ec) ? "not a regular file" : std::strerror(ENOENT));
  }
  vtkNew<VtkMessageLog> log;
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  log->watch(reader);
  log->watch(reader->GetExecutive());
  reader->SetReaderErrorObserver(log);
  reader->SetParserErrorObserver(log);
  reader->SetFileName(path.c_str());
  install_quiet_output_window();
  // The XML header first: its point and cell counts are checked before VTK allocates for them.
  reader->UpdateInformation();
  if (log->has_errors() || reader->GetErrorCode() != vtkErrorCode::NoError) {
    throw_unreadable(path, vtk_reason(*log, reader->GetErrorCode()));
  }
  reader->SetupUpdateExtent(0, 1, 0);
  check_counts_fit(path, reader->GetNumberOfPoints(), reader->GetNumberOfCells());
  reader->Update();
  if (log->has_errors() || reader->GetErrorCode() != vtkErrorCode::NoError) {
    throw_unreadable(path, vtk_reason(*log, reader->GetErrorCode()));
  }
  if (!ends_with_closing_tag(path)) throw_unreadable(path, "truncated: no closing </VTKFile> tag");
  vtkUnstructuredGrid* grid = reader->GetOutput();
  if (!grid) throw_unreadable(path, "no unstructured grid in the file");
  return frame_of(grid, path);
}

void quiet_vtk_messages() { install_quiet_output_window(); }

}  // namespace pbf
