#include <gtest/gtest.h>

#include "config/case_file.hpp"
#include "core/error.hpp"

namespace bedmix::config {
namespace {

std::string message_of(auto&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

constexpr const char* example = R"(model = "dem"
[time]
dt = 1e-5
end = 1
[particles]
diameter = 1e-3
[particles.fill]
count = 100
lower = [0.0, 0, 0.0]
)";

TEST(CaseFile, ReadsTypedValuesAndDefaults) {
  auto c = CaseFile::from_string(example, "case.toml");
  auto root = c.root();
  EXPECT_EQ(root.string("model"), "dem");
  EXPECT_DOUBLE_EQ(root.table("time").number("dt", Range::positive()), 1e-5);
  EXPECT_DOUBLE_EQ(root.table("time").number("end"), 1.0);  // an integer is a number
  EXPECT_DOUBLE_EQ(root.table("time").number("start", 0.0), 0.0);
  EXPECT_EQ(root.table("particles").table("fill").integer("count"), 100);
  EXPECT_EQ(root.table("particles").table("fill").vec3("lower"), (Vec3{0, 0, 0}));
  EXPECT_DOUBLE_EQ(root.table("particles").number("diameter"), 1e-3);
  EXPECT_FALSE(root.has_table("gas"));
  EXPECT_DOUBLE_EQ(root.table("gas").number("pressure", 1e5), 1e5);
  EXPECT_NO_THROW(c.check_unused());
}

TEST(CaseFile, UnknownKeyIsNamedWithSuggestionAndLine) {
  auto c = CaseFile::from_string("[time]\ndt = 1e-5\nedn = 2.0\n", "case.toml");
  c.root().table("time").number("dt");
  c.root().table("time").number("end", 1.0);
  const auto msg = message_of([&] { c.check_unused(); });
  EXPECT_NE(msg.find("time.edn"), std::string::npos) << msg;
  EXPECT_NE(msg.find("case.toml:3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean 'end'"), std::string::npos) << msg;
}

TEST(CaseFile, UnknownTableIsReportedWhole) {
  auto c = CaseFile::from_string("[tiem]\ndt = 1e-5\n", "case.toml");
  c.root().table("time").number("dt", 1e-5);
  const auto msg = message_of([&] { c.check_unused(); });
  EXPECT_NE(msg.find("tiem"), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean 'time'"), std::string::npos) << msg;
}

TEST(CaseFile, OutOfRangeAndWrongTypeAndNanAreErrorsWithLocation) {
  auto c = CaseFile::from_string("[time]\ndt = -1.0\nend = \"long\"\nx = nan\n", "case.toml");
  auto t = c.root().table("time");
  auto msg = message_of([&] { t.number("dt", Range::positive()); });
  EXPECT_NE(msg.find("time.dt = -1 is out of range: it must be > 0"), std::string::npos) << msg;
  EXPECT_NE(msg.find("case.toml:2:"), std::string::npos) << msg;
  msg = message_of([&] { t.number("end"); });
  EXPECT_NE(msg.find("must be a number, not a string"), std::string::npos) << msg;
  msg = message_of([&] { t.number("x"); });
  EXPECT_NE(msg.find("not a finite number"), std::string::npos) << msg;
  msg = message_of([&] { t.number("missing"); });
  EXPECT_NE(msg.find("required"), std::string::npos) << msg;
}

TEST(CaseFile, SyntaxErrorNamesLineAndColumn) {
  const auto msg = message_of([] { CaseFile::from_string("[time]\ndt = = 3\n", "bad.toml"); });
  EXPECT_NE(msg.find("not valid TOML"), std::string::npos) << msg;
  EXPECT_NE(msg.find("bad.toml:2:"), std::string::npos) << msg;
}

TEST(CaseFile, OverridesParseAsTomlAndCreateTables) {
  auto c = CaseFile::from_string(example, "case.toml");
  c.set("time.dt=2e-5");
  c.set("gas.pressure = 3.2e6");
  c.set("model=tfm");
  c.set("domain.periodic=[true, false, false]");
  auto root = c.root();
  EXPECT_DOUBLE_EQ(root.table("time").number("dt"), 2e-5);
  EXPECT_DOUBLE_EQ(root.table("gas").number("pressure"), 3.2e6);
  EXPECT_EQ(root.string("model"), "tfm");
  EXPECT_EQ(root.table("domain").booleans("periodic", {}), (std::vector<bool>{true, false, false}));
  const auto msg = message_of([&] { root.table("time").number("dt", Range::closed(0, 1e-6)); });
  EXPECT_NE(msg.find("--set time.dt=2e-5"), std::string::npos) << msg;
  EXPECT_NE(c.to_toml().find("pressure = 3200000"), std::string::npos) << c.to_toml();
}

TEST(CaseFile, BadOverridesAreErrors) {
  auto c = CaseFile::from_string(example, "case.toml");
  EXPECT_NE(message_of([&] { c.set("novalue"); }).find("key=value"), std::string::npos);
  EXPECT_NE(message_of([&] { c.set("time=3"); }).find("is a table"), std::string::npos);
  EXPECT_NE(message_of([&] { c.set("model.x=3"); }).find("not a table"), std::string::npos);
}

TEST(CaseFile, ChoiceSuggestsValidNames) {
  auto c = CaseFile::from_string("[drag]\nmodel = \"beetsra\"\n", "case.toml");
  constexpr std::string_view names[] = {"van_der_hoef", "beetstra", "gidaspow"};
  const auto msg = message_of([&] { c.root().table("drag").choice("model", "beetstra", names); });
  EXPECT_NE(msg.find("did you mean 'beetstra'"), std::string::npos) << msg;
}

TEST(CaseFile, ArraysOfTablesAreTrackedPerElement) {
  auto c = CaseFile::from_string("[[walls]]\npoint = [0,0,0]\n[[walls]]\npoint = [1,0,0]\nnormall = [1,0,0]\n",
                                 "case.toml");
  auto walls = c.root().tables("walls");
  ASSERT_EQ(walls.size(), 2u);
  for (auto& w : walls) {
    w.vec3("point");
    w.vec3("normal", Vec3{0, 0, 1});
  }
  const auto unused = c.unused_keys();
  ASSERT_EQ(unused.size(), 1u);
  EXPECT_NE(unused[0].find("walls[1].normall"), std::string::npos) << unused[0];
  EXPECT_NE(unused[0].find("did you mean 'normal'"), std::string::npos) << unused[0];
}

TEST(CaseFile, RelativeFilesResolveAgainstTheCaseFolder) {
  auto c = CaseFile::from_string("[particles]\nfile = \"p.csv\"\n", "cases/x.toml", "cases");
  EXPECT_EQ(*c.root().table("particles").file_path("file"), std::filesystem::path("cases/p.csv"));
}

constexpr KeyRename test_renames[] = {{"time.dt", "time.step"}, {"time.snapshot_interval", "output.every"}};

TEST(CaseFile, AnOldKeyNameIsReadAsTheNewOneWithAWarning) {
  auto c = CaseFile::from_string("[time]\nend = 1\ndt = 2e-5\nsnapshot_interval = 0.01\n", "case.toml");
  c.accept_old_names(test_renames);
  EXPECT_DOUBLE_EQ(c.root().table("time").number("step", Range::positive()), 2e-5);
  EXPECT_DOUBLE_EQ(c.root().table("output").number("every", 1.0), 0.01);  // into another table
  EXPECT_DOUBLE_EQ(c.root().table("time").number("end"), 1.0);
  EXPECT_NO_THROW(c.check_unused());
  ASSERT_EQ(c.warnings().size(), 2u);
  const std::string& w = c.warnings()[0];
  EXPECT_NE(w.find("case.toml:3:"), std::string::npos) << w;
  EXPECT_NE(w.find("time.dt is the old name of time.step"), std::string::npos) << w;
  EXPECT_NE(w.find("docs/case-files.md"), std::string::npos) << w;
  EXPECT_NE(c.warnings()[1].find("time.snapshot_interval is the old name of output.every"), std::string::npos)
      << c.warnings()[1];
  c.root().table("time").number("step");  // asked again: no second warning
  EXPECT_EQ(c.warnings().size(), 2u);
}

TEST(CaseFile, AnOldKeyNameOutOfRangeIsReportedAtItsPlace) {
  auto c = CaseFile::from_string("[time]\ndt = -1\n", "case.toml");
  c.accept_old_names(test_renames);
  const auto msg = message_of([&] { c.root().table("time").number("step", Range::positive()); });
  EXPECT_NE(msg.find("case.toml:2:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("time.dt, the old name of time.step"), std::string::npos) << msg;
}

TEST(CaseFile, BothTheOldAndTheNewNameIsAnError) {
  auto c = CaseFile::from_string("[time]\ndt = 2e-5\nstep = 1e-5\n", "case.toml");
  c.accept_old_names(test_renames);
  const auto msg = message_of([&] { c.root().table("time").number("step"); });
  EXPECT_NE(msg.find("both time.step and its old name time.dt"), std::string::npos) << msg;
  EXPECT_NE(msg.find("remove time.dt"), std::string::npos) << msg;
}

TEST(CaseFile, AnOldNameSetOnTheCommandLineWorksToo) {
  auto c = CaseFile::from_string("[time]\nend = 1\n", "case.toml");
  c.accept_old_names(test_renames);
  c.set("time.dt=3e-5");
  EXPECT_DOUBLE_EQ(c.root().table("time").number("step"), 3e-5);
  ASSERT_EQ(c.warnings().size(), 1u);
  EXPECT_NE(c.warnings()[0].find("--set time.dt=3e-5"), std::string::npos) << c.warnings()[0];
}

TEST(CaseFile, OldNamesAreRewrittenToTheNewOnesForComparison) {
  auto old = CaseFile::from_string("[time]\nend = 1.0\ndt = 2e-5\n[output]\nlog_every = 0.1\n", "old.toml");
  auto moved = CaseFile::from_string("[time]\nsnapshot_interval = 0.01\n[output]\nlog_every = 0.1\n", "old.toml");
  auto now = CaseFile::from_string("[time]\nend = 1.0\nstep = 2e-5\n[output]\nlog_every = 0.1\n", "new.toml");
  auto now_moved = CaseFile::from_string("[output]\nlog_every = 0.1\nevery = 0.01\n", "new.toml");
  for (CaseFile* c : {&old, &moved, &now, &now_moved}) {
    c->accept_old_names(test_renames);
    c->rewrite_old_names();
  }
  EXPECT_EQ(old.to_toml(), now.to_toml());
  EXPECT_EQ(moved.to_toml(), now_moved.to_toml()) << "the emptied [time] goes";
}

TEST(CaseFile, WithoutTheRenameTheOldKeyIsUnknown) {
  auto c = CaseFile::from_string("[time]\ndt = 2e-5\n", "case.toml");
  EXPECT_DOUBLE_EQ(c.root().table("time").number("step", 1e-5), 1e-5);
  const auto msg = message_of([&] { c.check_unused(); });
  EXPECT_NE(msg.find("time.dt"), std::string::npos) << msg;
}

}  // namespace
}  // namespace bedmix::config
