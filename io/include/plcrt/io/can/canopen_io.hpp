#pragma once
// CANopen remote I/O as plcrt I/O modules.
//
// The *map* of a machine's bus says which CANopen devices are on it and which of their objects
// carry which channel, with the scaling to engineering units. One syntax serves both sides:
//
//   map:
//     nodes:
//       io:   {id: 1, eds: ../../io/eds/plcrt_io401.eds}             # CiA 401 generic I/O
//       enc1: {id: 11, eds: ../../io/eds/plcrt_enc406.eds}           # CiA 406 encoder
//       lab:  {id: 21, eds: ../../io/eds/plcrt_truth.eds, bus: lab}  # on a second bus
//     channels:
//       valve_cmd: {to: [io.ao1, io.ao2, io.ao3], scale: 0.30518 mV, unit: V, safe: 5 V}
//       q:         {from: [enc1.position, enc2.position, enc3.position], unit: m}
//       pressure:  {from: [io.ai1, io.ai2], scale: 30.518 Pa, unit: Pa}
//
// `to` channels go to the machine (master -> node, RPDOs), `from` channels come from it (node ->
// master, TPDOs). An object is `node.name` with a profile name (CiA 401: ai1..ai8 = 6401h sub
// 1..8, ao1..ao8 = 6411h, di1..di8 = bit 0..7 of 6000h sub 1, do1..do8 = bit of 6200h sub 1;
// CiA 406: position = 6004h, speed = 6030h sub 1) or `node.6401.2` / `node.0x2000.1` (index and
// sub-index in hex). Engineering value = offset + scale * counts; `scale` and `offset` are one
// quantity or a list with one per object (a channel of mixed units). A 406 position without a
// scale takes the step of 6005h sub 1 (nanometres) from the EDS, and activation checks it
// against the device.
//
// - Module `canopen.master`: one module drives the buses of a map. Per scan: read() takes
//   every frame that arrived (TPDOs, heartbeats, EMCY) without blocking; write() sends the
//   RPDOs, then SYNC, then the master's heartbeat when due. Activation (off the scan path)
//   checks each node's device type and identity against its EDS by SDO, writes its PDO
//   mapping, heartbeat times and (CiA 401) the analogue outputs' error values = the channels'
//   safe values, then starts it (NMT). A node whose heartbeat stops for `heartbeat_timeout`, a
//   bus-off controller, or a node that rebooted drive the node's channels to Lost and the
//   fault policy (latched until the module is reset or activated again).
// - EmulatedMachine (the node side): a plant module behind emulated CANopen devices with object
//   dictionaries from their EDS files, SDO servers, NMT, synchronous PDOs, heartbeat producer
//   and consumer, EMCY. It steps the plant once per SYNC (CiA 301 synchronous PDOs: at a SYNC
//   the inputs are sampled and the outputs received since the last SYNC take effect), so a run
//   is deterministic whatever the bus timing. Used in process by module `canopen.emulator` (on
//   an in-memory bus, for `sim` and tests) and over SocketCAN by `plcrt canopen-node`.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "plcrt/io/can/bus.hpp"
#include "plcrt/io/can/canopen.hpp"
#include "plcrt/io/can/eds.hpp"
#include "plcrt/runtime/io_module.hpp"

namespace plcrt::can {

struct ObjRef {
  std::string node;
  int node_ix = -1;
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  DataType type = DataType::Integer16;
  int bits = 16;
  int bit = -1;  // di/do: one bit of an 8-bit object
  SourceMark mark;
};

struct MapNode {
  std::string name;
  int id = 0;
  std::string eds_path;
  std::string bus = "field";  // logical bus name
  Eds eds;
  int profile = 0;            // low 16 bits of 1000h (401, 406, ...), 0 when the EDS has none
  SourceMark mark;
};

struct MapChannel {
  std::string name;
  bool to_machine = false;
  std::string unit = "1";
  double scale = 1.0, offset = 0.0;  // the same for every element, unless lists are given
  std::vector<double> scales, offsets;  // per element (a list in the map), else empty
  bool scale_given = false;
  double scale_of(std::size_t e) const { return e < scales.size() ? scales[e] : scale; }
  double offset_of(std::size_t e) const { return e < offsets.size() ? offsets[e] : offset; }
  double safe = 0.0;
  std::vector<ObjRef> objs;
  SourceMark mark;
};

struct CanMap {
  std::vector<MapNode> nodes;
  std::vector<MapChannel> channels;
  std::vector<std::string> buses;  // logical bus names in order of first use
  int node_index(const std::string& name) const;
};

// Reads a `map:` value ({nodes: ..., channels: ...}). EDS paths are relative to the file the
// path was written in (the mark of the value), else to base_dir.
bool parse_can_map(const Node& map, const std::string& base_dir, CanMap& out, Diagnostics& d);

// How the PDOs of one node are laid out: each entry says which map object rides where.
struct PdoSlot {
  int channel = -1, element = 0;  // index into CanMap::channels and the element of the channel
  int byte = 0;                   // offset in the frame
  int bytes = 2;
  int bit = -1;
  DataType type = DataType::Integer16;
};
struct PdoLayout {
  int node_ix = -1;
  int number = 0;  // 0..3: TPDO/RPDO 1..4 of the node
  std::uint32_t cob = 0;
  int len = 0;
  std::vector<PdoEntry> mapping;
  std::vector<PdoSlot> slots;
};
// TPDOs (node -> master, `from` channels) and RPDOs (`to` channels), in map order, packed
// greedily into 8-byte frames, at most four each per node (the predefined connection set).
bool layout_pdos(const CanMap& m, std::vector<PdoLayout>& tpdos, std::vector<PdoLayout>& rpdos, Diagnostics& d, const SourceMark& where);

// Bits on the wire per SYNC period of one logical bus: SYNC, the PDOs, and the heartbeats
// (each node's and the master's, averaged over the period).
struct BusLoad {
  std::string bus;
  double bits_per_period = 0;
  double capacity_bits = 0;  // bitrate * period
  int frames_per_period = 0;
  double load() const { return capacity_bits > 0 ? bits_per_period / capacity_bits : 0; }
};
std::vector<BusLoad> bus_load(const CanMap& m, const std::vector<PdoLayout>& tpdos, const std::vector<PdoLayout>& rpdos,
                              double period, double bitrate, double heartbeat, bool master_heartbeat);

// Opens a bus by interface name: "mem:NAME" (the in-memory hub NAME of this process, or with
// private_hub a hub of its own that nobody else can join), else SocketCAN.
struct OpenBus {
  std::shared_ptr<MemHub> hub;       // in-memory
  std::unique_ptr<Bus> owned;        // SocketCAN
  Bus* bus = nullptr;
};
bool open_bus(const std::string& iface, std::uint32_t bitrate, OpenBus& out, std::string& error, bool private_hub = false);

IoModuleType canopen_master_type();

// A plant module from {type: emulator..., params...} (the standard I/O registry's types but the
// CANopen master itself); parameter paths relative to the file the value was written in.
std::unique_ptr<IoModule> build_plant_module(const Node& plant, const IoContext& ctx, Diagnostics& d);

// ---- the node side ------------------------------------------------------------------------------

// A node file (`plcrt canopen-node FILE`): the plant (an emulator module with its parameters),
// the bus map and the period the plant steps per SYNC, read from its YAML tree; `dir` is the
// file's folder (relative paths in the plant and the map).
struct NodeFile {
  std::unique_ptr<IoModule> plant;
  CanMap map;
  double period = 0.001;
};
bool parse_node_file(const Node& root, const std::string& dir, NodeFile& out, Diagnostics& d);

class EmulatedNode;

struct MachineOptions {
  double period = 0.001;            // the plant's step per SYNC [s]
  bool free_run = false;            // step the plant by itself when SYNC stops (a real machine's physics go on)
};

class EmulatedMachine {
 public:
  // plant: a configured plant module; map: its bus map; the buses by logical name.
  EmulatedMachine(std::unique_ptr<IoModule> plant, CanMap map, MachineOptions o);
  ~EmulatedMachine();
  EmulatedMachine(const EmulatedMachine&) = delete;
  EmulatedMachine& operator=(const EmulatedMachine&) = delete;
  // Checks that every map channel names a plant channel of the right direction and size.
  bool check(Diagnostics& d) const;
  // Attaches the buses (logical name -> bus) and sends every node's boot-up.
  bool attach(const std::vector<std::pair<std::string, Bus*>>& buses, std::int64_t now_ns, std::string& error);
  // Handles every frame waiting on the buses; a SYNC steps the plant. Returns the SYNCs handled.
  int poll(std::int64_t now_ns);
  // Steps the plant without a SYNC (free run while the master is silent).
  void free_step(std::int64_t now_ns);
  std::int64_t syncs() const { return syncs_; }
  IoModule& plant() { return *plant_; }
  const CanMap& map() const { return map_; }
  // Counters for the summary: frames seen, SDO requests, EMCYs sent, masters lost.
  struct Stats {
    std::uint64_t frames = 0, sdo = 0, rpdo = 0, tpdo = 0, emcy = 0, master_lost = 0, bad_frames = 0, unknown = 0;
  };
  const Stats& stats() const { return stats_; }
  std::int64_t last_sync_ns() const { return last_sync_ns_; }
  void reset();

 private:
  void step(std::int64_t now_ns, bool from_sync);
  std::unique_ptr<IoModule> plant_;
  CanMap map_;
  MachineOptions opt_;
  std::vector<std::unique_ptr<EmulatedNode>> nodes_;
  std::vector<Bus*> buses_;  // by logical bus index (map_.buses)
  std::vector<int> plant_ch_;  // per map channel: the plant's channel index
  std::int64_t syncs_ = 0, last_sync_ns_ = 0;
  Stats stats_;
  bool plant_fault_ = false;
  friend class EmulatedNode;
};

}  // namespace plcrt::can
