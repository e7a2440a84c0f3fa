// Manifests: per-clip fps, style and exclusion by glob, with clear errors.
#include <gtest/gtest.h>

#include "offline/motion/manifest.hpp"
#include "offline/motion/motion_library.hpp"
#include "offline/motion/procedural_dancer.hpp"
#include "rt/motion/bvh_writer.hpp"
#include "rt/core/error.hpp"
#include "test_support.hpp"

namespace d2m {
namespace {

TEST(Manifest, GlobsLaterRulesOverride) {
  const auto dir = test::temp_dir("manifest");
  test::write_text(dir / "m.json", R"({"clips": {"60_*": {"fps": 60, "style": "salsa"}, "60_06*": {"exclude": true}}})");
  const auto m = read_manifest((dir / "m.json").string());
  EXPECT_EQ(*m.settings_for("60_01_scaled").fps, 60.0);
  EXPECT_EQ(m.settings_for("60_01_scaled").style, "salsa");
  EXPECT_TRUE(m.settings_for("60_06_scaled").exclude);
  EXPECT_FALSE(m.settings_for("61_01").fps.has_value());
}

// A later rule that sets only fps or style leaves an earlier exclusion alone (it used to reset it).
TEST(Manifest, ALaterRuleWithoutExcludeKeepsAnExclusion) {
  const auto dir = test::temp_dir("manifest-exclude");
  test::write_text(dir / "m.json", R"({"clips": {"60_06*": {"exclude": true}, "60_*": {"fps": 60}, "*": {"style": "salsa"}}})");
  const auto m = read_manifest((dir / "m.json").string());
  EXPECT_TRUE(m.settings_for("60_06_scaled").exclude);
  EXPECT_EQ(*m.settings_for("60_06_scaled").fps, 60.0);
  EXPECT_FALSE(m.settings_for("60_01").exclude);
  // And a later rule that says so explicitly does include it again.
  test::write_text(dir / "m2.json", R"({"clips": {"60_*": {"exclude": true}, "60_06*": {"exclude": false}}})");
  EXPECT_FALSE(read_manifest((dir / "m2.json").string()).settings_for("60_06_scaled").exclude);
  EXPECT_TRUE(read_manifest((dir / "m2.json").string()).settings_for("60_01").exclude);
}

TEST(Manifest, BadManifestsAreErrors) {
  const auto dir = test::temp_dir("manifest-bad");
  for (const char* text : {"{", R"({"clips": []})", R"({"clips": {"a": {"fps": -1}}})", R"({"clips": {"a": {"speed": 2}}})"}) {
    test::write_text(dir / "m.json", text);
    EXPECT_THROW(read_manifest((dir / "m.json").string()), InputError) << text;
  }
}

TEST(Manifest, AppliedWhenLoadingAFolder) {
  const auto dir = test::temp_dir("manifest-load");
  for (std::uint32_t s : {1u, 2u, 3u}) {
    auto g = generate_dance_clip({.bpm = 120, .seconds = 3, .fps = 120, .seed = s});
    write_bvh_file((dir / ("take_" + std::to_string(s) + ".bvh")).string(), g.clip);
  }
  test::write_text(dir / "d2m-manifest.json", R"({"clips": {"take_*": {"fps": 60}, "take_2": {"exclude": true}}})");
  const auto clips = load_clips({.paths = {dir.string()}});
  ASSERT_EQ(clips.size(), 2u);
  EXPECT_NEAR(clips[0].clip.fps(), 60.0, 1e-9);
  const auto forced = load_clips({.paths = {dir.string()}, .fps = 30.0});
  EXPECT_NEAR(forced[0].clip.fps(), 30.0, 1e-9);  // the command line wins
}

}  // namespace
}  // namespace d2m
