// A module type that this build leaves out (an optional part configured OFF, such as Cyclone
// DDS) is refused with the reason, at the type's position, not as an unknown name.
#include <gtest/gtest.h>

#include "harness.hpp"
#include "plcrt/diagrams/loader.hpp"
#include "plcrt/diagrams/yaml_reader.hpp"
#include "plcrt/io/standard.hpp"

using namespace plcrt;

TEST(MissingModuleType, IsRefusedWithTheReasonAtTheTypesPosition) {
  IoRegistry io;
  register_standard_io(io);
  io.add_missing("dds.subscribe", "this plcrt is built without Cyclone DDS");
  const std::string text =
      "period: 1 ms\n"
      "blocks:\n"
      "  g: {type: math.gain, k: 2, in: link.values}\n"
      "io:\n"
      "  link: {type: dds.subscribe, topic: x}\n";
  Diagnostics diag;
  Node root;
  DiagramDoc doc;
  ASSERT_TRUE(read_yaml_text(text, "d.yaml", root, diag));
  ASSERT_TRUE(load_diagram_node(root, "d.yaml", plcrt::testing::standard_registry(), doc, diag)) << diag.str();
  EXPECT_FALSE(build_diagram(doc, plcrt::testing::standard_registry(), &io, diag));
  EXPECT_NE(diag.str().find("d.yaml:5:16: error: I/O module type 'dds.subscribe' is not in this build: this plcrt is built without Cyclone DDS"),
            std::string::npos)
      << diag.str();
  EXPECT_EQ(diag.str().find("unknown I/O module type"), std::string::npos) << diag.str();
}
