// .fis / .fll / tree readers and the .fis writer: roundtrips, agreement with fuzzylite's own
// importer, and the messages for malformed files (line numbers, found vs expected).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "fl_oracle.hpp"

using namespace plcrt::fuzzy;

namespace {
std::string slurp(const std::string& p) {
  std::ifstream f(p);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}
const std::string kSeed002 = std::string(PLCRT_SOURCE_DIR) + "/diagrams/examples/fuzzy/seed002_position.fis";
const std::string kData = std::string(PLCRT_SOURCE_DIR) + "/tests/data/fuzzy/";

std::string errors_of_fis(const std::string& text) {
  FisSpec f;
  plcrt::Diagnostics d;
  EXPECT_FALSE(read_fis_text(text, "bad.fis", f, d));
  return d.str();
}
std::string errors_of_fll(const std::string& text) {
  FisSpec f;
  plcrt::Diagnostics d;
  EXPECT_FALSE(read_fll_text(text, "bad.fll", f, d));
  return d.str();
}
const char* kSmall = R"([System]
Name='small'
Type='mamdani'
NumInputs=1
NumOutputs=1
NumRules=2
AndMethod='min'
OrMethod='max'
ImpMethod='min'
AggMethod='max'
DefuzzMethod='centroid'

[Input1]
Name='x'
Range=[0 1]
NumMFs=2
MF1='lo':'trimf',[-1 0 1]
MF2='hi':'trimf',[0 1 2]

[Output1]
Name='y'
Range=[0 10]
NumMFs=2
MF1='a':'trimf',[0 2.5 5]
MF2='b':'trapmf',[4 6 8 10]

[Rules]
1, 1 (1) : 1
-2, 2 (0.5) : 1
)";
}  // namespace

TEST(FuzzyFis, ReadsSeed002AndRoundtripsExactly) {
  FisSpec f;
  plcrt::Diagnostics d;
  ASSERT_TRUE(read_fis_text(slurp(kSeed002), kSeed002, f, d)) << d.str();
  EXPECT_EQ(f.inputs.size(), 2u);
  EXPECT_EQ(f.rules.size(), 49u);
  EXPECT_EQ(f.inputs[0].terms[0].type, MfType::Zmf);
  EXPECT_EQ(f.inputs[0].terms[3].type, MfType::Pimf);
  EXPECT_EQ(f.outputs[0].terms[6].type, MfType::Smf);
  const std::string text = write_fis(f);
  FisSpec g;
  ASSERT_TRUE(read_fis_text(text, "roundtrip.fis", g, d)) << d.str();
  EXPECT_TRUE(f == g);
  EXPECT_EQ(write_fis(g), text);  // export(import(export(x))) == export(x)
}

TEST(FuzzyFis, RoundtripKeepsEveryFeature) {
  FisSpec f;
  plcrt::Diagnostics d;
  ASSERT_TRUE(read_fis_text(kSmall, "small.fis", f, d)) << d.str();
  f.and_method = AndMethod::Prod;
  f.or_method = OrMethod::Probor;
  f.imp_method = ImpMethod::Prod;
  f.agg_method = AggMethod::Probor;
  f.defuzz = Defuzz::Lom;
  f.rules[0].use_or = true;
  f.rules[1].weight = 0.1;  // not exactly representable: shortest-form printing must still roundtrip
  f.outputs[0].terms[0].params[1] = 1.0 / 3.0;
  FisSpec g;
  ASSERT_TRUE(read_fis_text(write_fis(f), "rt.fis", g, d)) << d.str();
  EXPECT_TRUE(f == g) << write_fis(f) << "\n---\n" << write_fis(g);
}

TEST(FuzzyFis, AgreesWithFuzzyliteFisImporter) {
  // fuzzylite's own .fis importer reads the same file; both engines must give the same outputs
  // (centroid: ours exact, fuzzylite at resolution 100000).
  FisSpec f;
  plcrt::Diagnostics d;
  ASSERT_TRUE(read_fis_text(kSmall, "small.fis", f, d)) << d.str();
  std::unique_ptr<fl::Engine> fle(fl::FisImporter().fromString(kSmall));
  fle->getOutputVariable(0)->setDefuzzifier(new fl::Centroid(100000));
  Engine e(f);
  for (double x = 0.0; x <= 1.0; x += 0.0625) {
    fle->getInputVariable(0)->setValue(x);
    fle->process();
    const double z = fle->getOutputVariable(0)->getValue();
    if (std::isnan(z)) {  // x = 1: neither 'lo' nor 'not hi' fires; MATLAB: mid-range
      EXPECT_DOUBLE_EQ(e({x})[0], 5.0);
      continue;
    }
    EXPECT_NEAR(e({x})[0], z, 1e-6) << "x=" << x;
  }
}

TEST(FuzzyFis, MalformedFilesGiveLineNumbers) {
  std::string t = kSmall;
  t.replace(t.find("'trimf',[-1 0 1]"), 16, "'trimff',[-1 0 1]");
  const std::string e1 = errors_of_fis(t);
  EXPECT_NE(e1.find("bad.fis:17:1: error: unknown membership function 'trimff'"), std::string::npos) << e1;
  EXPECT_NE(e1.find("did you mean 'trimf'"), std::string::npos) << e1;

  t = kSmall;
  t.replace(t.find("-2, 2 (0.5) : 1"), 15, "-2, 2 (0.5) : 3");
  const std::string e2 = errors_of_fis(t);
  EXPECT_NE(e2.find("bad.fis:29:1: error: rule '-2, 2 (0.5) : 3': connection '3'; expected 1 (AND) or 2 (OR)"),
            std::string::npos) << e2;

  t = kSmall;
  t.replace(t.find("NumMFs=2"), 8, "NumMFs=3");
  const std::string e3 = errors_of_fis(t);
  EXPECT_NE(e3.find("bad.fis:13:1: error: [Input1] NumMFs=3 but 2 MF lines found"), std::string::npos) << e3;

  t = kSmall;
  t.replace(t.find("[0 2.5 5]"), 9, "[5 2.5 0]");
  const std::string e4 = errors_of_fis(t);
  EXPECT_NE(e4.find("bad.fis:24:1: error: output 'y', term 'a': trimf [5 2.5 0]; expected a <= b <= c"),
            std::string::npos) << e4;

  t = kSmall;
  t.replace(t.find("1, 1 (1) : 1"), 12, "3, 1 (1) : 1");
  const std::string e5 = errors_of_fis(t);
  EXPECT_NE(e5.find("bad.fis:28:1: error: rule 1: input 1 ('x') term index 3; expected 0 (don't care) or +-1..2"),
            std::string::npos) << e5;

  const std::string e6 = errors_of_fis("garbage\n");
  EXPECT_NE(e6.find("bad.fis:1:1: error: found 'garbage'; expected Key=Value"), std::string::npos) << e6;
  EXPECT_NE(e6.find("no [System] section"), std::string::npos) << e6;
}

TEST(FuzzyFll, ReadsFllAndMatchesFuzzylite) {
  const std::string text = slurp(kData + "tipper.fll");
  FisSpec f;
  plcrt::Diagnostics d;
  ASSERT_TRUE(read_fll_text(text, "tipper.fll", f, d)) << d.str();
  EXPECT_EQ(f.inputs.size(), 2u);
  EXPECT_EQ(f.outputs[0].terms.size(), 3u);
  std::unique_ptr<fl::Engine> fle(fl::FllImporter().fromString(text));
  fle->getOutputVariable(0)->setDefuzzifier(new fl::Centroid(100000));
  Engine e(f);
  for (double a = 0; a <= 10; a += 1.25)
    for (double b = 0; b <= 10; b += 1.25) {
      fle->getInputVariable(0)->setValue(a);
      fle->getInputVariable(1)->setValue(b);
      fle->process();
      EXPECT_NEAR(e({a, b})[0], fle->getOutputVariable(0)->getValue(), 3e-5) << a << "," << b;
    }
}

TEST(FuzzyFll, MalformedFllGivesLineNumbers) {
  const std::string e1 = errors_of_fll("Engine: x\nInputVariable: a\n  range: 0 1\n  term: lo Trianglee 0 0 1\n");
  EXPECT_NE(e1.find("bad.fll:4:3: error: term 'lo': unknown or unsupported term type 'Trianglee'"), std::string::npos) << e1;
  EXPECT_NE(e1.find("did you mean 'Triangle'"), std::string::npos) << e1;
  const std::string e2 = errors_of_fll(
      "Engine: x\nInputVariable: a\n  range: 0 1\n  term: lo Triangle 0 0 1\nOutputVariable: y\n  range: 0 1\n"
      "  aggregation: Maximum\n  defuzzifier: Centroid 100\n  term: t Triangle 0 0.5 1\nRuleBlock: rb\n"
      "  conjunction: Minimum\n  implication: Minimum\n  rule: if a is lo and a is hi then y is t\n");
  EXPECT_NE(e2.find("bad.fll:13:3: error: rule 'if a is lo and a is hi then y is t': input 'a' has no term 'hi'; "
                    "expected 'lo'"),
            std::string::npos) << e2;
  const std::string e3 = errors_of_fll("Engine: x\nInputVariable: a\n  range: 0 one\n");
  EXPECT_NE(e3.find("bad.fll:3:3: error: range '0 one'; expected two finite numbers 'lo hi'"), std::string::npos) << e3;
}

TEST(FuzzyRuleText, ParsesAndPrintsReadableRules) {
  FisSpec f;
  plcrt::Diagnostics d;
  ASSERT_TRUE(read_fis_text(kSmall, "small.fis", f, d)) << d.str();
  Rule r;
  ASSERT_TRUE(parse_rule_text("if x is not hi then y is b with 0.5", f, {}, r, d)) << d.str();
  EXPECT_EQ(r.ante, std::vector<int>{-2});
  EXPECT_EQ(r.cons, std::vector<int>{2});
  EXPECT_EQ(r.weight, 0.5);
  EXPECT_EQ(rule_text(r, f), "if x is not hi then y is b with 0.5");
  plcrt::Diagnostics d2;
  EXPECT_FALSE(parse_rule_text("if x is lo then y is c", f, {}, r, d2));
  EXPECT_NE(d2.str().find("output 'y' has no term 'c'; expected 'a' or 'b'"), std::string::npos) << d2.str();
}

// What MATLAB reads and files from its tools contain: a UTF-8 byte-order mark, the
// DisableStructuralChecks line of newer versions, '%' comments after parameters, negative Gaussian
// sigmas (only sigma^2 matters), repeated term names (rules use indices), an input and an output of
// the same name, NOT consequents.
TEST(FuzzyFis, AcceptsWhatMatlabReads) {
  std::string t = "\xEF\xBB\xBF" + std::string(kSmall);
  t.replace(t.find("Type='mamdani'"), 14, "Type='mamdani'\nDisableStructuralChecks=0");
  t.replace(t.find("MF1='lo':'trimf',[-1 0 1]"), 25, "MF1='lo':'gaussmf',[-0.5 0]   % sigma < 0, as clustering writes");
  t.replace(t.find("MF2='hi'"), 8, "MF2='lo'");  // a repeated term name
  t.replace(t.find("Name='y'"), 8, "Name='x'");  // output named like the input
  t.replace(t.find("-2, 2 (0.5) : 1"), 15, "-2, -2 (0.5) : 1");  // NOT consequent
  FisSpec f;
  plcrt::Diagnostics d;
  ASSERT_TRUE(read_fis_text(t, "ok.fis", f, d)) << d.str();
  EXPECT_EQ(f.name, "small");
  EXPECT_EQ(f.inputs[0].terms[0].params[0], -0.5);
  EXPECT_EQ(f.inputs[0].terms[1].name, "lo");
  EXPECT_EQ(f.outputs[0].name, "x");
  EXPECT_EQ(f.rules[1].cons[0], -2);
  // The written form reads back equal (the NOT consequent keeps its sign).
  FisSpec g;
  ASSERT_TRUE(read_fis_text(write_fis(f), "rt.fis", g, d)) << d.str();
  EXPECT_TRUE(f == g);
  // gaussmf with sigma -s is gaussmf with s.
  const double pm[2] = {-0.5, 0.0}, pp[2] = {0.5, 0.0};
  for (double x : {-1.0, -0.2, 0.3, 2.0}) EXPECT_EQ(mf_eval(MfType::Gaussmf, pm, x), mf_eval(MfType::Gaussmf, pp, x));
  // Still refused: sigma 0, a bad DisableStructuralChecks value; a '%' inside a quoted name is text.
  std::string z = kSmall;
  z.replace(z.find("'trimf',[-1 0 1]"), 16, "'gaussmf',[0 0]");
  EXPECT_NE(errors_of_fis(z).find("gaussmf sigma is 0"), std::string::npos);
  std::string q = kSmall;
  q.replace(q.find("Type='mamdani'"), 14, "Type='mamdani'\nDisableStructuralChecks=yes");
  EXPECT_NE(errors_of_fis(q).find("bad.fis:4:1: error: DisableStructuralChecks = 'yes'; expected 0 or 1"), std::string::npos)
      << errors_of_fis(q);
  std::string pct = kSmall;
  pct.replace(pct.find("MF1='lo'"), 8, "MF1='5%lo'");
  ASSERT_TRUE(read_fis_text(pct, "pct.fis", f, d)) << d.str();
  EXPECT_EQ(f.inputs[0].terms[0].name, "5%lo");
}
