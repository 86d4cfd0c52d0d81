// Tests of the config tree and ConfigReader: values keep their file, line and column, and every
// kind of bad value is reported at its location.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <vector>

#include "skillab/config.hpp"

using skillab::Bounds;
using skillab::ConfigError;
using skillab::ConfigNode;
using skillab::ConfigReader;

namespace {

ConfigNode parse(const std::string& text) { return ConfigNode::parse(text, "exp.yaml"); }

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

// Parsed nodes remember the 1-based line and column of their value.
TEST(ConfigNode, RemembersLocations) {
  const ConfigNode n = parse("a: 1\nb:\n  c: [1, 2]\n  d: hello\n");
  ASSERT_TRUE(n.is_map());
  EXPECT_EQ(n.find("a")->loc().describe(), "exp.yaml:1:4");
  EXPECT_EQ(n.at_path("b.d")->loc().describe(), "exp.yaml:4:6");
  EXPECT_EQ(n.key_loc("b").describe(), "exp.yaml:2:1");
  EXPECT_EQ(n.at_path("b.c")->items().size(), 2u);
}

// A YAML syntax error names the file and the line where the parser stopped.
TEST(ConfigNode, SyntaxErrorHasLocation) {
  const std::string e = error_of([] { parse("a: [1, 2\nb: 3\n"); });
  EXPECT_NE(e.find("exp.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("YAML syntax error"), std::string::npos) << e;
}

// A key written twice in one map is an error at the second occurrence.
TEST(ConfigNode, DuplicateKeyIsAnError) {
  const std::string e = error_of([] { parse("a: 1\nb: 2\na: 3\n"); });
  EXPECT_NE(e.find("exp.yaml:3:1"), std::string::npos) << e;
  EXPECT_NE(e.find("duplicate key 'a'"), std::string::npos) << e;
}

// A duplicate far down a map of 200,000 keys is found (by a hash set, not a scan per key) and
// reported at its own line with the line of the first occurrence.
TEST(ConfigNode, DuplicateKeyInBigMapHasLine) {
  std::string text;
  text.reserve(200'001 * 12);
  for (int i = 0; i < 200'000; ++i) {
    text += "k" + std::to_string(i) + ": " + std::to_string(i) + "\n";
    if (i == 150'000) text += "k17: again\n";  // line 150,002
  }
  const std::string e = error_of([&] { parse(text); });
  EXPECT_NE(e.find("exp.yaml:150002:1"), std::string::npos) << e;
  EXPECT_NE(e.find("duplicate key 'k17' (first at line 18)"), std::string::npos) << e;
  // Without the duplicate every key is read, in order.
  text.clear();
  for (int i = 0; i < 200'000; ++i)
    text += "k" + std::to_string(i) + ": " + std::to_string(i) + "\n";
  const ConfigNode n = parse(text);
  ASSERT_EQ(n.entries().size(), 200'000u);
  EXPECT_EQ(n.entries()[123'456].key, "k123456");
  EXPECT_EQ(n.find("k199999")->as_int(), 199'999);
}

// Duplicates are found in every map, nested ones and maps inside lists too; the same key in two
// different maps is fine.
TEST(ConfigNode, DuplicateKeyInNestedMaps) {
  EXPECT_NE(error_of([] { parse("a:\n  x: 1\n  x: 2\n"); }).find("exp.yaml:3:3: duplicate key 'x'"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse("l:\n  - {x: 1, y: 2, x: 3}\n"); }).find("duplicate key 'x'"),
            std::string::npos);
  EXPECT_EQ(parse("a: {x: 1}\nb: {x: 2}\n").at_path("b.x")->as_int(), 2);
}

namespace {
// Nine levels of nine aliases each: 9^9 (about 387 million) nodes once expanded, from 9 lines.
std::string alias_bomb() {
  std::string t = "l0: &l0 [x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i < 9; ++i) {
    const std::string prev = "*l" + std::to_string(i - 1);
    t += "l" + std::to_string(i) + ": &l" + std::to_string(i) + " [";
    for (int k = 0; k < 9; ++k) t += (k ? ", " : "") + prev;
    t += "]\n";
  }
  return t;
}
}  // namespace

// An alias bomb is refused before it is expanded: the error names the file, the line and column of
// the alias that would pass the limit, and the limit.
TEST(ConfigNode, AliasBombIsRefused) {
  const std::string e = error_of([] { parse(alias_bomb()); });
  EXPECT_NE(e.find("exp.yaml:7:"), std::string::npos) << e;
  EXPECT_NE(e.find("more than 1000000 nodes (the limit"), std::string::npos) << e;
}

// Aliases within the limits are still copies of their anchor; an alias inside its own anchor is an
// error, not an endless copy.
TEST(ConfigNode, AliasesWithinLimits) {
  const ConfigNode n = parse("base: &b {x: 1, l: [2, 3]}\nother: *b\nname: &s word\nagain: *s\n");
  EXPECT_EQ(n.at_path("other.x")->as_int(), 1);
  EXPECT_EQ(n.at_path("other.l")->items()[1].as_int(), 3);
  EXPECT_EQ(n.find("again")->text(), "word");
  const std::string e = error_of([] { parse("a: &a [1, *a]\n"); });
  EXPECT_NE(e.find("exp.yaml:1:"), std::string::npos) << e;
}

// More alias uses than the limit are refused even when each copies one scalar.
TEST(ConfigNode, TooManyAliasesAreRefused) {
  std::string t = "s: &s x\nl: [";
  for (int i = 0; i < 10'001; ++i) t += i ? ", *s" : "*s";
  t += "]\n";
  const std::string e = error_of([&] { parse(t); });
  EXPECT_NE(e.find("exp.yaml:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("more than 10000 aliases"), std::string::npos) << e;
}

// Nesting deeper than the limit is refused at the line and column where it passes the limit.
TEST(ConfigNode, DeepNestingIsRefused) {
  const std::string deep = "a: " + std::string(150, '[') + std::string(150, ']') + "\n";
  const std::string e = error_of([&] { parse(deep); });
  EXPECT_NE(e.find("exp.yaml:1:103"), std::string::npos) << e;
  EXPECT_NE(e.find("deeper than 100 levels (the limit)"), std::string::npos) << e;
  EXPECT_NO_THROW(parse("a: " + std::string(99, '[') + std::string(99, ']') + "\n"));
}

// A file larger than the limit is refused before it is read, naming the file and the limit; a text
// over a smaller limit too.
TEST(ConfigNode, OversizedFileIsRefused) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("skillab-big-" + std::to_string(::getpid()) + ".yaml");
  {
    std::ofstream out(path, std::ios::binary);
    out << "a: 1\n#" << std::string((16u << 20) + 10, 'x') << "\n";
  }
  const std::string e = error_of([&] { ConfigNode::load_file(path.string()); });
  std::filesystem::remove(path);
  EXPECT_NE(e.find(path.string() + ": the file is 16777233 bytes, more than the limit of 16777216"),
            std::string::npos)
      << e;
  skillab::YamlLimits small;
  small.max_bytes = 10;
  EXPECT_NE(error_of([&] {
              ConfigNode::parse("a: 1\nb: 2\nc: 3\n", "s.yaml", small);
            }).find("s.yaml: the YAML text is 15 bytes, more than the limit of 10 bytes"),
            std::string::npos);
}

// Scalars convert to numbers, integers and booleans with YAML's spellings; quoted text stays a
// string.
TEST(ConfigNode, ScalarConversions) {
  const ConfigNode n = parse("x: 1.5e-2\ni: -7\nb: yes\nq: \"3\"\ninf: .inf\n");
  EXPECT_DOUBLE_EQ(n.find("x")->as_double(), 0.015);
  EXPECT_EQ(n.find("i")->as_int(), -7);
  EXPECT_TRUE(n.find("b")->as_bool());
  EXPECT_THROW(n.find("q")->as_double(), ConfigError);
  EXPECT_EQ(n.find("q")->as_string(), "3");
  EXPECT_TRUE(std::isinf(n.find("inf")->as_double()));
}

// Emitting and re-parsing gives the same tree (the resolved config written to a run is
// re-runnable).
TEST(ConfigNode, YamlRoundTrip) {
  const ConfigNode n = parse(
      "seed: 3\nname: \"a: b\"\nlist: [1, 2.5, x]\nnested:\n  - {k: 1}\n  - {k: 2}\nempty: {}\n"
      "quoted: \"7\"\n");
  const ConfigNode again = ConfigNode::parse(n.to_yaml(), "again.yaml");
  EXPECT_EQ(again.to_yaml(), n.to_yaml());
  EXPECT_EQ(again.find("name")->as_string(), "a: b");
  EXPECT_TRUE(again.find("quoted")->quoted());
  EXPECT_EQ(again.at_path("list")->items()[1].as_double(), 2.5);
}

// Deep merge combines maps key by key and replaces everything else.
TEST(ConfigNode, MergeIsDeepForMaps) {
  ConfigNode base = parse("a: {x: 1, y: 2}\nb: [1, 2]\n");
  base.merge(parse("a: {y: 3, z: 4}\nb: [9]\n"));
  EXPECT_EQ(base.at_path("a.x")->as_int(), 1);
  EXPECT_EQ(base.at_path("a.y")->as_int(), 3);
  EXPECT_EQ(base.at_path("a.z")->as_int(), 4);
  EXPECT_EQ(base.find("b")->items().size(), 1u);
}

// ConfigReader returns defaults for absent keys and the written values otherwise.
TEST(ConfigReader, DefaultsAndValues) {
  const ConfigNode n = parse("rate: 0.5\ncount: 4\non: false\nmode: fast\nv: [1, 2, 3]\n");
  ConfigReader r(n, "encoder");
  EXPECT_DOUBLE_EQ(r.number("rate", 0.1), 0.5);
  EXPECT_DOUBLE_EQ(r.number("absent", 0.1), 0.1);
  EXPECT_EQ(r.integer("count", 1), 4);
  EXPECT_FALSE(r.flag("on", true));
  EXPECT_EQ(r.text("mode", "slow", {"slow", "fast"}), "fast");
  EXPECT_EQ(r.numbers("v", {}, 3), (std::vector<double>{1, 2, 3}));
  EXPECT_NO_THROW(r.finish());
}

// An unknown key is reported at its own line and column, with the nearest known key suggested.
TEST(ConfigReader, UnknownKeySuggestsNearest) {
  const ConfigNode n = parse("learning_rate: 0.1\nlerning_rat: 2\n");
  ConfigReader r(n, "encoder");
  r.number("learning_rate", 0.1);
  const std::string e = error_of([&] { r.finish(); });
  EXPECT_NE(e.find("exp.yaml:2:1"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key 'lerning_rat'"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'learning_rate'"), std::string::npos) << e;
}

// A value of the wrong type is reported at the value's location with what was expected.
TEST(ConfigReader, WrongTypeHasLocation) {
  const ConfigNode n = parse("a: 1\nrate: fast\n");
  ConfigReader r(n, "encoder");
  const std::string e = error_of([&] { r.number("rate", 0.1); });
  EXPECT_NE(e.find("exp.yaml:2:7"), std::string::npos) << e;
  EXPECT_NE(e.find("expected a number"), std::string::npos) << e;
  EXPECT_NE(e.find("encoder.rate"), std::string::npos) << e;
}

// Out-of-range values name the allowed range; open bounds exclude the limit.
TEST(ConfigReader, OutOfRangeNamesTheRange) {
  const ConfigNode n = parse("p: 1.5\nq: 0\nk: 11\n");
  ConfigReader r(n, "clusterer");
  std::string e = error_of([&] { r.number("p", 0.5, Bounds::range(0, 1)); });
  EXPECT_NE(e.find("exp.yaml:1:4"), std::string::npos) << e;
  EXPECT_NE(e.find("[0, 1]"), std::string::npos) << e;
  e = error_of([&] { r.number("q", 0.5, Bounds::positive()); });
  EXPECT_NE(e.find("> 0"), std::string::npos) << e;
  e = error_of([&] { r.integer("k", 3, Bounds::range(1, 10)); });
  EXPECT_NE(e.find("exp.yaml:3:4"), std::string::npos) << e;
}

// A string outside the allowed choices lists them and suggests the nearest.
TEST(ConfigReader, ChoiceSuggestsNearest) {
  const ConfigNode n = parse("precision: dubble\n");
  ConfigReader r(n, "encoder");
  const std::string e = error_of([&] { r.text("precision", "float", {"float", "double"}); });
  EXPECT_NE(e.find("did you mean 'double'"), std::string::npos) << e;
}

// A list of the wrong length is an error naming the expected count.
TEST(ConfigReader, ListLength) {
  const ConfigNode n = parse("cell: [1, 2, 3]\n");
  ConfigReader r(n, "simulator");
  const std::string e = error_of([&] { r.integers("cell", {2, 2}, 2); });
  EXPECT_NE(e.find("expected 2 integers, got 3"), std::string::npos) << e;
}

// An absent section reads as all defaults; a section that is not a map is an error.
TEST(ConfigReader, AbsentAndNonMapSections) {
  ConfigReader absent(nullptr, "learner");
  EXPECT_DOUBLE_EQ(absent.number("gamma", 0.9), 0.9);
  EXPECT_NO_THROW(absent.finish());
  const ConfigNode n = parse("learner: 3\n");
  EXPECT_THROW(ConfigReader(*n.find("learner"), "learner"), ConfigError);
}

// A text with CR-only line endings is read line by line (YAML counts a lone CR as a line break),
// with the lines located as written; CR LF reads as before.
TEST(ConfigNode, CrOnlyLineEndingsAreLineBreaks) {
  const ConfigNode n = parse("# a comment\rseed: 3\rencoder:\r  gain: 2\r");
  ASSERT_TRUE(n.is_map());
  ASSERT_NE(n.find("seed"), nullptr);
  EXPECT_EQ(n.find("seed")->as_int(), 3);
  EXPECT_EQ(n.find("seed")->loc().line, 2);
  const ConfigNode* g = n.at_path("encoder.gain");
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(g->as_double(), 2.0);
  EXPECT_EQ(g->loc().line, 4);
  const ConfigNode crlf = parse("# c\r\nseed: 4\r\n");
  EXPECT_EQ(crlf.find("seed")->as_int(), 4);
  EXPECT_EQ(crlf.find("seed")->loc().line, 2);
}

// A second YAML document in one file is an error at its place, not silently dropped.
TEST(ConfigNode, SecondDocumentIsAnError) {
  try {
    parse("seed: 1\n---\nseed: 2\n");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("exp.yaml:3:1: a second YAML document"), std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(parse("---\nseed: 1\n"));  // one document with its start marker
}

// Numbers are finite: `.inf` and a value beyond a double are refused, in one value or a list.
TEST(ConfigReader, NonFiniteNumbersAreRefused) {
  const ConfigNode n = parse("d: .inf\ne: -.inf\nl: [1, .inf]\nbig: 1e309\n");
  ConfigReader r(n, "curiosity");
  try {
    r.number("d", 1.0, Bounds::positive());
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "exp.yaml:1:4: curiosity.d: value .inf is not a finite number");
  }
  EXPECT_THROW(r.number("e", 1.0), ConfigError);
  EXPECT_THROW(r.numbers("l", {}), ConfigError);
  EXPECT_THROW(r.number("big", 1.0), ConfigError);
}

// int_value / int_values refuse an integer beyond an int where it is read, with its location and
// key, and read one inside as it is.
TEST(ConfigReader, IntValuesMustFitAnInt) {
  const ConfigNode n =
      parse("a: 2147483648\nb: [1, -2147483649]\nc: 2147483647\nd: [-2147483648, 4]\n");
  ConfigReader r(n, "simulator");
  try {
    r.int_value("a", 0);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "exp.yaml:1:4: simulator.a: value 2147483648 is out of range (an integer from "
              "-2147483648 to 2147483647 is expected here)");
  }
  try {
    r.int_values("b", {}, 2);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("exp.yaml:2:8: simulator.b: value -2147483649"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(r.int_value("c", 0), 2147483647);
  EXPECT_EQ(r.int_values("d", {}, 2), (std::vector<int>{std::numeric_limits<int>::min(), 4}));
  EXPECT_EQ(r.int_value("missing", 7), 7);
  EXPECT_EQ(r.int_values("missing_list", {1, 2}), (std::vector<int>{1, 2}));
}
