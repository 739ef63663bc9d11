// The SDO client and server (CiA 301 §7.2.4) against arbitrary frames, and against each other.
// The server answers from the object dictionary of the shipped CiA 401 device description plus a
// writable DOMAIN (2F00h) for segmented downloads. Each input is a sequence of commands:
//   0: a raw request to the server (its COB-ID forced to 600h + node);
//   1: start a client transfer (upload or download of up to 63 bytes) and feed it raw answers;
//   2: a client <-> server round trip through 2F00h: download, then upload the same bytes. With
//      no frame disturbed, the transfer must end Done and give the bytes back; with disturbed
//      frames it may abort, but must end (bounded steps) and never hang.
#include <string>
#include <vector>

#include "fuzz_input.hpp"
#include "plcrt/io/can/canopen.hpp"

using namespace plcrt;
using namespace plcrt::can;
using plcrt::fuzz::require;

namespace {

constexpr std::uint8_t kNode = 5;

ObjectDictionary base_od() {
  Eds eds;
  Diagnostics d;
  if (!load_eds(std::string(PLCRT_SOURCE_DIR) + "/io/eds/plcrt_io401.eds", eds, d, kNode)) std::abort();
  ObjectDictionary od = ObjectDictionary::from_eds(eds);
  od.add(0x2F00, 0, OdEntry{.type = DataType::Domain, .access = Access::RW, .name = "fuzz domain"});
  return od;
}

// Runs client and server against each other; `noise` disturbs frames in flight.
void round_trip(fuzz::Input& in, ObjectDictionary& od) {
  const std::size_t n = in.u8() % 64;
  std::vector<std::uint8_t> bytes(n);
  for (auto& b : bytes) b = in.u8();
  const std::uint8_t noise = in.u8();  // 0: a clean wire
  SdoServer server(od, kNode);
  SdoClient client(kNode);
  for (int pass = 0; pass < 2; ++pass) {
    Frame req = pass == 0 ? client.start_download(0x2F00, 0, bytes) : client.start_upload(0x2F00, 0);
    SdoClient::Step step = SdoClient::Step::Send;
    // 64 bytes take 10 segments; 40 exchanges bound any transfer that can end.
    for (int k = 0; k < 40 && step == SdoClient::Step::Send; ++k) {
      if (noise && in.u8() < noise) req.data[in.u8() % 8] ^= static_cast<std::uint8_t>(1u << (in.u8() % 8));
      Frame resp;
      if (!server.on_frame(req, resp)) break;  // the server answers nothing (e.g. a client abort)
      if (noise && in.u8() < noise) resp.data[in.u8() % 8] ^= static_cast<std::uint8_t>(1u << (in.u8() % 8));
      Frame next;
      step = client.on_frame(resp, next);
      if (step == SdoClient::Step::Aborted && !client.abort_by_server()) (void)server.on_frame(next, resp);
      req = next;
    }
    if (noise == 0) {
      require(step == SdoClient::Step::Done);
      if (pass == 1) require(client.data() == bytes);
    }
    if (client.busy()) (void)client.timeout();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const ObjectDictionary kOd = base_od();
  ObjectDictionary od = kOd;  // every input starts from the same dictionary
  SdoServer server(od, kNode);
  SdoClient client(kNode);
  fuzz::Input in(data, size);
  while (!in.done()) {
    switch (in.u8() % 3) {
      case 0: {
        Frame f = in.frame();
        f.id = kCobSdoRx + kNode;
        Frame resp;
        if (server.on_frame(f, resp)) require(resp.id == kCobSdoTx + kNode && resp.len == 8);
        break;
      }
      case 1: {
        const std::uint16_t index = in.u16();
        const std::uint8_t sub = in.u8();
        const std::uint8_t what = in.u8();
        std::vector<std::uint8_t> bytes(what % 64);
        for (auto& b : bytes) b = in.u8();
        Frame first = (what & 0x80) ? client.start_upload(index, sub) : client.start_download(index, sub, bytes);
        require(first.id == kCobSdoRx + kNode && first.len == 8);
        for (int k = 0; k < 16 && client.busy(); ++k) {
          Frame f = in.frame();
          f.id = kCobSdoTx + kNode;
          Frame next;
          const SdoClient::Step s = client.on_frame(f, next);
          if (s == SdoClient::Step::Send) require(next.id == kCobSdoRx + kNode && next.len == 8);
          require(s != SdoClient::Step::Ignored || f.rtr);  // a remote frame is no answer
        }
        if (client.busy()) {
          const Frame a = client.timeout();
          require(!client.busy() && a.data[0] == 0x80 && client.abort() == abort_code::kTimeout);
        }
        break;
      }
      default: round_trip(in, od); break;
    }
  }
  return 0;
}
