#include <iostream>

#include "commands.hpp"
#include "pbf/cl.hpp"

namespace pbf::app {

void add_devices_command(CLI::App& app, Commands& commands) {
  CLI::App* sub = app.add_subcommand("devices", "List OpenCL platforms and devices with the ids --device takes");
  commands.push_back({sub, [] {
                        const std::vector<DeviceInfo> devices = list_devices();
                        if (devices.empty()) {
                          std::cerr << "pbf: " << no_device_reason() << "\n";
                          return 1;
                        }
                        const DeviceInfo chosen = choose_device("");
                        std::string platform;
                        for (const DeviceInfo& d : devices) {
                          if (d.platform != platform) std::cout << "platform: " << (platform = d.platform) << "\n";
                          std::cout << "  " << d.id << (d.id == chosen.id ? " *" : "  ") << " " << d.name << " ["
                                    << d.type << ", " << d.compute_units << " compute units, "
                                    << (d.global_memory >> 20) << " MiB, " << d.version << "]\n";
                        }
                        std::cout << "* = default device (the first GPU, else the first device)\n";
                        return 0;
                      }});
}

}  // namespace pbf::app
