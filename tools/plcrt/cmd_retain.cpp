// plcrt retain show FILE [--json]: what a retain file holds (runtime/retain.hpp), block by block
// and element by element, after checking its magic, version, length and CRC. A file that does
// not decode is bad input (exit 2) with the reason; FILE.prev, the previous generation, is shown
// the same way by naming it.
#include <fstream>
#include <iterator>
#include <memory>

#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "plcrt/runtime/retain.hpp"

namespace plcrt::cli {

void add_retain_commands(CLI::App& app, Env& env) {
  auto* r = app.add_subcommand("retain", "Inspect retain files (the saved state of a diagram's retain: blocks)");
  r->require_subcommand(1);
  auto* c = r->add_subcommand("show", "Print a retain file: diagram, generation, every block's saved elements");
  auto file = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  c->add_option("file", *file, "retain file (FILE or FILE.prev)")->required();
  c->add_flag("--json", *json, "print it as a JSON object");
  c->callback([&env, file, json] {
    std::ifstream f(*file, std::ios::binary);
    if (!f) {
      env.err << "error: " << *file << ": cannot open the retain file\n";
      env.exit_code = 2;
      return;
    }
    const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    RetainImage img;
    std::string err;
    if (!decode_retain(bytes, img, err)) {
      env.err << "error: " << *file << ": " << err << "\n";
      env.exit_code = 2;
      return;
    }
    if (!*json) {
      env.out << describe_retain(img, *file);
      return;
    }
    nlohmann::ordered_json entries = nlohmann::ordered_json::array();
    for (const auto& e : img.entries) {
      nlohmann::ordered_json v = nlohmann::ordered_json::array();
      if (e.word) for (auto w : e.w) v.push_back(w);
      else for (double x : e.x) v.push_back(x);  // NaN and Inf print as null (JSON has neither)
      entries.push_back({{"block", e.path}, {"type", e.type}, {"element", e.element}, {"kind", e.word ? "words" : "reals"}, {"values", v}});
    }
    const nlohmann::ordered_json doc{{"file", *file},          {"format_version", kRetainFormatVersion}, {"diagram", img.diagram},
                                     {"identity", img.diagram_id}, {"generation", img.generation},        {"tick", img.tick},
                                     {"entries", entries}};
    env.out << doc.dump(2) << "\n";
  });
}

}  // namespace plcrt::cli
