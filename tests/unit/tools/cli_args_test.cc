// ArgReader and Progress (tools/cli_args.h): the argument syntax and the usage-error wording all
// six tools share.
#include "tools/cli_args.h"

#include <gtest/gtest.h>

#include <sstream>

#include "tools/cli_common.h"

namespace p25::tools {
namespace {

// A small tool: -i FILE, -n N (0..31), --count N (>= 1), -o FILE (repeatable), --mode a|b,
// --scale X (positive), --offset X (-1..1), --size WxH, -v, -h/--help and one positional.
struct Parsed {
  bool ok = false, help = false, verbose = false;
  std::string input, mode = "a", positional;
  std::vector<std::string> outputs;
  int n = 12, width = 640, height = 480;
  long count = 5;
  uint64_t bytes = 0;
  double scale = 1, offset = 0;
  std::string error;
};

Parsed Parse(const std::vector<std::string>& args) {
  Parsed p;
  ArgReader a("tool", args);
  while (a.Next()) {
    if (a.Is("-h", "--help")) {
      p.help = true;
    } else if (a.Is("-i")) {
      a.Value(&p.input, "a file");
    } else if (a.Is("-o", "--output")) {
      a.Append(&p.outputs, "a file");
    } else if (a.Is("-n")) {
      a.Int(&p.n, 0, 31);
    } else if (a.Is("--count")) {
      a.Int(&p.count, 1L);
    } else if (a.Is("--bytes")) {
      a.Int(&p.bytes);
    } else if (a.Is("--mode")) {
      a.Choice(&p.mode, {"a", "b", "c"});
    } else if (a.Is("--scale")) {
      a.PositiveDouble(&p.scale);
    } else if (a.Is("--offset")) {
      a.Double(&p.offset, -1, 1);
    } else if (a.Is("--size")) {
      a.Size(&p.width, &p.height, 1, 16384);
    } else if (a.Is("-v")) {
      p.verbose = true;
    } else {
      a.Positional(&p.positional);
    }
  }
  p.ok = !a.failed();
  p.error = a.error();
  return p;
}

TEST(CliArgs, ReadsFlagsValuesAndAPositional) {
  Parsed p = Parse({"-i",       "in.dae",
                    "-n",       "31",
                    "--count",  "7",
                    "-o",       "a.x3d",
                    "--output", "b.obj",
                    "--mode",   "b",
                    "--scale",  "0.5",
                    "--offset", "-1",
                    "--size",   "320x200",
                    "-v",       "scene.mp4",
                    "--bytes",  "18446744073709551615"});
  ASSERT_TRUE(p.ok) << p.error;
  EXPECT_EQ(p.input, "in.dae");
  EXPECT_EQ(p.n, 31);
  EXPECT_EQ(p.count, 7);
  EXPECT_EQ(p.outputs, (std::vector<std::string>{"a.x3d", "b.obj"}));  // alias, repeated
  EXPECT_EQ(p.mode, "b");
  EXPECT_EQ(p.scale, 0.5);
  EXPECT_EQ(p.offset, -1);
  EXPECT_EQ(p.width, 320);
  EXPECT_EQ(p.height, 200);
  EXPECT_TRUE(p.verbose);
  EXPECT_EQ(p.positional, "scene.mp4");
  EXPECT_EQ(p.bytes, UINT64_MAX);
  EXPECT_TRUE(p.error.empty());
}

TEST(CliArgs, DefaultsStayWhenAFlagIsAbsentAndARepeatOverwrites) {
  Parsed p = Parse({"-n", "3", "-n", "4"});
  ASSERT_TRUE(p.ok) << p.error;
  EXPECT_EQ(p.n, 4);
  EXPECT_EQ(p.count, 5);
  EXPECT_EQ(p.mode, "a");
  EXPECT_EQ(p.width, 640);
  EXPECT_TRUE(p.input.empty());
}

TEST(CliArgs, AValueIsTakenAsItIsEvenWithALeadingDash) {
  Parsed p = Parse({"-i", "-v"});
  ASSERT_TRUE(p.ok) << p.error;
  EXPECT_EQ(p.input, "-v");
  EXPECT_FALSE(p.verbose);
}

TEST(CliArgs, BothSpellingsOfAnAliasMatch) {
  EXPECT_TRUE(Parse({"-h"}).help);
  EXPECT_TRUE(Parse({"--help"}).help);
  EXPECT_FALSE(Parse({"-help"}).ok);
}

TEST(CliArgs, MissingValueNamesTheToolTheFlagAndWhatWasExpected) {
  EXPECT_EQ(Parse({"-i"}).error, "tool: -i expects a file, but it is the last argument");
  EXPECT_EQ(Parse({"-v", "-n"}).error,
            "tool: -n expects an integer 0..31, but it is the last argument");
  EXPECT_EQ(Parse({"--output"}).error,
            "tool: --output expects a file, but it is the last argument");  // as typed
  EXPECT_EQ(Parse({"--mode"}).error, "tool: --mode expects a, b or c, but it is the last argument");
}

TEST(CliArgs, OutOfRangeStatesTheRange) {
  Parsed p = Parse({"-n", "32"});
  EXPECT_FALSE(p.ok);
  EXPECT_EQ(p.error, "tool: -n expects an integer 0..31, got '32'");
  EXPECT_EQ(p.n, 12);  // untouched
  EXPECT_EQ(Parse({"-n", "-1"}).error, "tool: -n expects an integer 0..31, got '-1'");
  EXPECT_EQ(Parse({"--count", "0"}).error, "tool: --count expects an integer >= 1, got '0'");
  EXPECT_EQ(Parse({"--offset", "1.5"}).error, "tool: --offset expects a number -1..1, got '1.5'");
  EXPECT_EQ(Parse({"--scale", "0"}).error, "tool: --scale expects a positive number, got '0'");
  EXPECT_EQ(Parse({"--size", "0x10"}).error,
            "tool: --size expects WxH with W and H in 1..16384, got '0x10'");
  EXPECT_EQ(Parse({"--size", "10x16385"}).error,
            "tool: --size expects WxH with W and H in 1..16384, got '10x16385'");
}

TEST(CliArgs, NonNumbersAreRefused) {
  for (const char* bad : {"x", "", "1x", " 1", "1 ", "0x1", "1.0", "++1", "--1"}) {
    Parsed p = Parse({"-n", bad});
    EXPECT_FALSE(p.ok) << "'" << bad << "'";
    EXPECT_EQ(p.error, std::string("tool: -n expects an integer 0..31, got '") + bad + "'");
  }
  EXPECT_EQ(Parse({"--bytes", "-1"}).error,
            "tool: --bytes expects a non-negative integer, got '-1'");
  EXPECT_EQ(Parse({"--bytes", "+1"}).error,
            "tool: --bytes expects a non-negative integer, got '+1'");
  // One past UINT64_MAX and past LONG_MAX overflow rather than wrap.
  EXPECT_FALSE(Parse({"--bytes", "18446744073709551616"}).ok);
  EXPECT_FALSE(Parse({"--count", "9223372036854775808"}).ok);
  EXPECT_EQ(Parse({"--count", "+9223372036854775807"}).count, 9223372036854775807L);
  for (const char* bad : {"x", "1e", "nan", "inf", "-inf", "1,5"}) {
    EXPECT_EQ(Parse({"--scale", bad}).error,
              std::string("tool: --scale expects a positive number, got '") + bad + "'");
  }
  EXPECT_EQ(Parse({"--scale", "2e-3"}).scale, 2e-3);
  EXPECT_EQ(Parse({"--size", "12"}).error,
            "tool: --size expects WxH with W and H in 1..16384, got '12'");
  EXPECT_EQ(Parse({"--mode", "d"}).error, "tool: --mode expects a, b or c, got 'd'");
}

TEST(CliArgs, UnknownOptionsAndSecondPositionals) {
  EXPECT_EQ(Parse({"--frobnicate"}).error, "tool: unknown option '--frobnicate'");
  EXPECT_EQ(Parse({"-"}).error, "tool: unknown option '-'");
  EXPECT_EQ(Parse({"--size=3x4"}).error, "tool: unknown option '--size=3x4'");  // no --flag=value
  EXPECT_EQ(Parse({"a.dae", "b.dae"}).error, "tool: more than one input ('a.dae' and 'b.dae')");
}

TEST(CliArgs, StopsAtTheFirstError) {
  Parsed p = Parse({"-n", "x", "--frobnicate", "-i", "in.dae"});
  EXPECT_EQ(p.error, "tool: -n expects an integer 0..31, got 'x'");
  EXPECT_TRUE(p.input.empty());  // nothing after the error was read
}

TEST(CliArgs, ToolsWithoutPositionalsAndListsOfThem) {
  std::vector<std::string> args = {"a", "-q", "b"};
  ArgReader a("p25x", args);
  std::vector<std::string> inputs;
  bool quiet = false;
  while (a.Next()) {
    if (a.Is("-q")) {
      quiet = true;
    } else {
      a.Positionals(&inputs);
    }
  }
  EXPECT_FALSE(a.failed());
  EXPECT_TRUE(quiet);
  EXPECT_EQ(inputs, (std::vector<std::string>{"a", "b"}));

  std::vector<std::string> one = {"stray"};
  ArgReader b("p25x", one);
  while (b.Next()) b.Unknown();
  EXPECT_EQ(b.error(), "p25x: unexpected argument 'stray'");
}

TEST(CliArgs, RejectAndFailWordTheToolsOwnChecks) {
  std::vector<std::string> args = {"--frames", "3:1"};
  ArgReader a("p25play", args);
  ASSERT_TRUE(a.Next());
  std::string v;
  ASSERT_TRUE(a.Value(&v));
  EXPECT_FALSE(a.Reject("A:B with 0 <= A <= B"));
  EXPECT_EQ(a.error(), "p25play: --frames expects A:B with 0 <= A <= B, got '3:1'");
  EXPECT_FALSE(a.Next());

  ArgReader b("p25dec", args);
  ASSERT_TRUE(b.Next());
  EXPECT_FALSE(b.Fail("-i given twice"));
  EXPECT_EQ(b.error(), "p25dec: -i given twice");
}

TEST(CliArgs, MeaningAddsToTheNextValuesMessagesOnly) {
  std::vector<std::string> args = {"--time", "1", "--fps", "x"};
  ArgReader a("p25play", args);
  double time = 0, fps = 0;
  while (a.Next()) {
    if (a.Is("--time")) {
      a.Meaning("seconds").Double(&time);
    } else if (a.Is("--fps")) {
      a.PositiveDouble(&fps);  // no meaning: the one given for --time is gone
    }
  }
  EXPECT_EQ(time, 1);
  EXPECT_EQ(a.error(), "p25play: --fps expects a positive number, got 'x'");

  std::vector<std::string> bad = {"--time", "soon"}, last = {"--time"};
  ArgReader b("p25play", bad), c("p25play", last);
  ASSERT_TRUE(b.Next() && c.Next());
  EXPECT_FALSE(b.Meaning("seconds").Double(&time));
  EXPECT_EQ(b.error(), "p25play: --time expects a number (seconds), got 'soon'");
  EXPECT_FALSE(c.Meaning("seconds").Double(&time));
  EXPECT_EQ(c.error(), "p25play: --time expects a number (seconds), but it is the last argument");
}

TEST(CliArgs, HelpAndVersionAreTheSameInEveryTool) {
  for (const char* flag : {"-h", "--help", "--version", "-V"}) {
    std::vector<std::string> args = {flag};
    ArgReader a("tool", args);
    ASSERT_TRUE(a.Next());
    std::ostringstream out;
    const bool done = a.HelpOrVersion(out, "tool: help\n");
    EXPECT_EQ(done, std::string(flag) != "-V") << flag;
    EXPECT_EQ(out.str(), std::string(flag) == "--version" ? std::string(kVersion) + "\n"
                         : done                           ? "tool: help\n"
                                                          : "")
        << flag;
  }
}

TEST(CliArgs, UsagePrintsTheErrorThenTheUsageLine) {
  std::vector<std::string> args = {"-x"};
  ArgReader a("tool", args);
  while (a.Next()) a.Unknown();
  std::ostringstream err;
  EXPECT_EQ(a.Usage(err, "usage: tool -i IN\n"), kExitUsage);
  EXPECT_EQ(err.str(), "tool: unknown option '-x'\nusage: tool -i IN\n");
  const std::vector<std::string> empty;
  ArgReader none("tool", empty);
  std::ostringstream err2;
  EXPECT_FALSE(none.Next());
  EXPECT_EQ(none.Usage(err2, "usage: tool -i IN\n"), kExitUsage);
  EXPECT_EQ(err2.str(), "usage: tool -i IN\n");
}

TEST(CliArgs, NumberParsers) {
  int64_t i = 0;
  EXPECT_TRUE(ArgReader::ParseInt64("-9223372036854775808", &i));
  EXPECT_EQ(i, INT64_MIN);
  EXPECT_FALSE(ArgReader::ParseInt64("-9223372036854775809", &i));
  EXPECT_FALSE(ArgReader::ParseInt64("-", &i));
  uint64_t u = 0;
  EXPECT_TRUE(ArgReader::ParseUint64("007", &u));
  EXPECT_EQ(u, 7u);
  EXPECT_FALSE(ArgReader::ParseUint64("-0", &u));
  double d = 0;
  EXPECT_TRUE(ArgReader::ParseDouble("-2.5", &d));
  EXPECT_EQ(d, -2.5);
  EXPECT_FALSE(ArgReader::ParseDouble("1e999", &d));  // not finite
}

TEST(Progress, RewritesOneLineOnATerminalAndClearsIt) {
  std::ostringstream err;
  {
    Progress p("p25enc", true, err, /*tty=*/true);
    p.Step("reading the scene");
    p.Step("encoding");
    p.Done();
    EXPECT_EQ(err.str(),
              "\rp25enc: reading the scene"
              "\rp25enc: encoding         "  // padded over the longer line
              "\r                         \r");
    p.Done();  // once
  }
  EXPECT_EQ(err.str().size(), 3 * 26u + 1);
}

TEST(Progress, SilentWhenOffOrNotATerminalExceptForLogLines) {
  std::ostringstream off, pipe;
  {
    Progress p("p25capture", false, off, true);
    p.Step("x");
    p.Log(30, 30, "frame 30");
  }
  EXPECT_TRUE(off.str().empty());
  {
    Progress p("p25capture", true, pipe, /*tty=*/false);
    p.Step("reading");
    for (int n = 1; n <= 60; ++n) p.Log(n, 30, "frame " + std::to_string(n));
  }
  EXPECT_EQ(pipe.str(), "p25capture: frame 30\np25capture: frame 60\n");
}

TEST(Progress, ClearsOnDestructionWhenTheToolForgot) {
  std::ostringstream err;
  {
    Progress p("t", true, err, true);
    p.Log(1, 30, "frame 1");
  }
  EXPECT_EQ(err.str(), "\rt: frame 1\r          \r");
}

}  // namespace
}  // namespace p25::tools
