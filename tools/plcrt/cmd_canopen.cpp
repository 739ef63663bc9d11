// plcrt canopen-node FILE --bus IFACE [--bus NAME=IFACE ...]: an emulated machine behind CANopen
// devices on SocketCAN (io/include/plcrt/io/can/canopen_io.hpp). FILE names the plant (an
// emulator module with its parameters), the bus map (the same syntax as the master's `map:`)
// and the period the plant steps per SYNC:
//
//   plant: {type: emulator.ph_ldr, temperature: 24 degC}
//   map: {include: ph_ldr.canmap.yaml}
//   period: 1 ms
//
// The plant steps once per SYNC of the map's first bus, so what the master sees depends on the
// SYNCs it sent, not on when they arrived. With --free-run the plant goes on by itself (on the
// wall clock) once SYNCs have stopped for three periods, as a real machine would while its
// controller is away: the devices then drive their error values (the master's safe values).
// plcrt check FILE.eds / FILE.dcf checks a device description (cmd_core.cpp).
#include <poll.h>
#include <time.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <memory>

#include "cli.hpp"
#include "common.hpp"
#include "plcrt/diagrams/yaml_reader.hpp"
#include "plcrt/io/can/canopen_io.hpp"
#include "plcrt/io/can/socketcan.hpp"
#include "plcrt/runtime/units.hpp"

namespace plcrt::cli {

namespace {

std::atomic<int> g_stop{0};
extern "C" void on_stop(int sig) { g_stop.store(sig, std::memory_order_relaxed); }

std::int64_t mono_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

bool load_node_file(const std::string& path, can::NodeFile& out, Diagnostics& d) {
  Node root;
  return read_yaml_file(path, root, d) && can::parse_node_file(root, std::filesystem::path(path).parent_path().string(), out, d);
}

}  // namespace

void add_canopen_commands(CLI::App& app, Env& env) {
  auto* c = app.add_subcommand("canopen-node",
                               "Run an emulated machine behind CANopen devices on SocketCAN (CiA 401 I/O, CiA 406 encoders, "
                               "heartbeat, EMCY), its plant stepped once per SYNC");
  auto file = std::make_shared<std::string>();
  auto buses = std::make_shared<std::vector<std::string>>();
  auto duration = std::make_shared<double>(0.0);
  auto free_run = std::make_shared<bool>(false);
  c->add_option("file", *file, "node file: plant, map, period")->required();
  c->add_option("--bus", *buses, "interface of the map's first bus (vcan0), or NAME=IFACE for the bus NAME; repeatable")->required();
  c->add_option("--duration", *duration, "stop after this many seconds of wall time (0: until SIGINT or SIGTERM)");
  c->add_flag("--free-run", *free_run, "step the plant by itself when SYNCs stop for three periods");
  c->callback([&env, file, buses, duration, free_run] {
    if (!(*duration >= 0) || !std::isfinite(*duration)) {
      env.err << "error: --duration " << *duration << ": expected a finite number of seconds >= 0\n";
      env.exit_code = 2;
      return;
    }
    Diagnostics d;
    can::NodeFile nf;
    const bool ok = load_node_file(*file, nf, d);
    std::unique_ptr<can::EmulatedMachine> m;
    if (ok) {
      can::MachineOptions mo;
      mo.period = nf.period;
      mo.free_run = *free_run;
      m = std::make_unique<can::EmulatedMachine>(std::move(nf.plant), nf.map, mo);
      m->check(d);
    }
    // Bind the map's buses to interfaces.
    std::vector<std::string> ifaces(nf.map.buses.size());
    for (const auto& b : *buses) {
      const auto eq = b.find('=');
      std::string name = eq == std::string::npos ? "" : b.substr(0, eq), iface = eq == std::string::npos ? b : b.substr(eq + 1);
      std::size_t ix = 0;
      if (!name.empty()) {
        const auto it = std::find(nf.map.buses.begin(), nf.map.buses.end(), name);
        if (it == nf.map.buses.end()) {
          d.error({}, "--bus " + b + ": the map has no bus '" + name + "' (its buses: " + quoted_list(nf.map.buses, " and ") + ")");
          continue;
        }
        ix = static_cast<std::size_t>(it - nf.map.buses.begin());
      }
      if (iface.empty() || iface.rfind("mem:", 0) == 0) {
        d.error({}, "--bus " + b + ": expected a SocketCAN interface like vcan0 or can0");
        continue;
      }
      if (ix < ifaces.size()) ifaces[ix] = iface;
    }
    for (std::size_t i = 0; ok && i < ifaces.size(); ++i)
      if (ifaces[i].empty()) d.error({}, "the map's bus '" + nf.map.buses[i] + "' is not bound to an interface: --bus " + nf.map.buses[i] + "=IFACE");
    print_diagnostics(env, d);
    if (!ok || d.has_errors()) {
      env.err << *file << ": " << d.error_count() << " error" << (d.error_count() == 1 ? "" : "s") << "\n";
      env.exit_code = 2;
      return;
    }
    std::vector<can::OpenBus> open(ifaces.size());
    std::vector<std::pair<std::string, can::Bus*>> bind;
    std::vector<pollfd> fds;
    for (std::size_t i = 0; i < ifaces.size(); ++i) {
      std::string err;
      if (!can::open_bus(ifaces[i], 1000000, open[i], err)) {
        env.err << "error: bus '" << nf.map.buses[i] << "': " << err << "\n";
        env.exit_code = 1;
        return;
      }
      bind.push_back({nf.map.buses[i], open[i].bus});
#if PLCRT_WITH_SOCKETCAN
      if (auto* s = dynamic_cast<can::SocketCanBus*>(open[i].bus)) fds.push_back(pollfd{s->fd(), POLLIN, 0});
#endif
    }
    Diagnostics pd;
    if (!m->plant().configure(pd) || !m->plant().activate(pd)) {
      print_diagnostics(env, pd);
      env.exit_code = 1;
      return;
    }
    std::string err;
    const std::int64_t t0 = mono_ns();
    if (!m->attach(bind, t0, err)) {
      env.err << "error: " << err << "\n";
      env.exit_code = 1;
      return;
    }
    g_stop.store(0);
    struct sigaction sa {};
    sa.sa_handler = on_stop;
    sigemptyset(&sa.sa_mask);
    struct sigaction old_int {}, old_term {};
    ::sigaction(SIGINT, &sa, &old_int);
    ::sigaction(SIGTERM, &sa, &old_term);
    env.out << "canopen-node: " << m->map().nodes.size() << " nodes of " << *file << " on";
    for (std::size_t i = 0; i < ifaces.size(); ++i) env.out << " " << nf.map.buses[i] << "=" << ifaces[i];
    env.out << ", plant '" << m->plant().name() << "' stepped per SYNC (" << format_seconds(nf.period) << ")\n";
    env.out.flush();
    const auto period_ns = static_cast<std::int64_t>(std::llround(nf.period * 1e9));
    std::int64_t next_free = 0;
    std::uint64_t free_steps = 0;
    while (g_stop.load(std::memory_order_relaxed) == 0) {
      const std::int64_t now = mono_ns();
      if (*duration > 0 && static_cast<double>(now - t0) * 1e-9 >= *duration) break;
      m->poll(now);
      if (*free_run && m->syncs() > 0 && now - m->last_sync_ns() > 3 * period_ns) {
        if (next_free == 0 || now - next_free > 10 * period_ns) next_free = now;
        while (next_free <= now) {
          m->free_step(now);
          ++free_steps;
          next_free += period_ns;
        }
      } else {
        next_free = 0;
      }
      (void)::poll(fds.data(), static_cast<nfds_t>(fds.size()), 1);
    }
    ::sigaction(SIGINT, &old_int, nullptr);
    ::sigaction(SIGTERM, &old_term, nullptr);
    const auto& s = m->stats();
    env.out << "canopen-node: " << m->syncs() << " SYNCs, " << s.frames << " frames in (" << s.sdo << " SDO, " << s.rpdo << " RPDO, "
            << s.bad_frames << " malformed, " << s.unknown << " not for these nodes), " << s.tpdo << " TPDOs and " << s.emcy
            << " EMCYs out; master lost " << s.master_lost << " times; " << free_steps << " free-run steps\n";
    m->plant().deactivate();
    m->plant().cleanup();
  });
}

}  // namespace plcrt::cli
