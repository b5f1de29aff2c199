#include <set>
#include <sstream>

#include "pbf/cl.hpp"
#include "pbf/embedded_kernels.hpp"

namespace pbf {

namespace {

const EmbeddedFile* find_file(const std::vector<EmbeddedFile>& files, std::string_view name) {
  for (const EmbeddedFile& f : files)
    if (f.name == name) return &f;
  return nullptr;
}

bool ends_with(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

// Copies `file` into out, expanding `#include "x"` of embedded files once each, and keeping
// #line markers so compiler messages point at the real file and line.
void append_with_includes(const std::vector<EmbeddedFile>& files, const EmbeddedFile& file,
                          std::set<std::string_view>& included, std::string& out) {
  out += "#line 1 \"" + std::string(file.name) + "\"\n";
  std::istringstream lines{std::string(file.text)};
  std::string line;
  int number = 0;
  while (std::getline(lines, line)) {
    ++number;
    const auto first = line.find_first_not_of(" \t");
    if (first != std::string::npos && line.compare(first, 8, "#include") == 0) {
      const auto open = line.find('"');
      const auto close = line.rfind('"');
      if (open != std::string::npos && close > open) {
        const std::string name = line.substr(open + 1, close - open - 1);
        if (const EmbeddedFile* header = find_file(files, name)) {
          if (included.insert(header->name).second) append_with_includes(files, *header, included, out);
          out += "#line " + std::to_string(number + 1) + " \"" + std::string(file.name) + "\"\n";
          continue;
        }
      }
    }
    out += line;
    out += '\n';
  }
}

}  // namespace

std::string assemble_program_source(const std::vector<EmbeddedFile>& files) {
  std::string source;
  std::set<std::string_view> included;
  for (const EmbeddedFile& f : files)
    if (ends_with(f.name, ".cl")) append_with_includes(files, f, included, source);
  return source;
}

cl::Program& ClContext::program() {
  if (!built_) {
    program_ = build_program(embedded_kernels());
    built_ = true;
  }
  return program_;
}

// Release builds trade IEEE corner cases (denormals, signed zeros) for speed; results stay
// deterministic on a given device and build.
const char* kernel_build_options() { return "-cl-std=CL1.2 -cl-mad-enable -cl-no-signed-zeros -cl-denorms-are-zero"; }

cl::Program ClContext::build_program(const std::vector<EmbeddedFile>& files) {
  const std::string source = assemble_program_source(files);
  cl::Program program;
  try {
    program = cl::Program(context_, source);
  } catch (const cl::Error& e) {
    throw_device_error(e, "creating the OpenCL program");
  }
  const char* options = kernel_build_options();
  try {
    program.build(std::vector<cl::Device>{device_}, options);
  } catch (const cl::Error& e) {
    std::string log;
    try {
      log = program.getBuildInfo<CL_PROGRAM_BUILD_LOG>(device_);
    } catch (const cl::Error&) {
    }
    throw DeviceError("OpenCL program build failed on " + info_.name + " with " + cl_error_name(e.err()) +
                          ":\n" + log,
                      e.err(), log);
  }
  return program;
}

}  // namespace pbf
