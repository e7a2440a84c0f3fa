// The viewer against a real X server (Xvfb, Mesa's llvmpipe): a screenshot of a known pose puts the
// figure where it belongs, frame dumps, the live view, and the errors (bad BVH, bad audio, no display).
#include <gtest/gtest.h>

#include <stb/stb_image.h>

#include "test_support.hpp"
#include "xvfb.hpp"

namespace d2m {
namespace {

namespace fs = std::filesystem;

// A stick figure in cm standing in a T-pose: hips at 95, head at the top, feet at 0, arms out along x.
// The root's x channel moves it `shift_x` to the side (the camera must follow).
std::string t_pose_bvh(double shift_x) {
  const std::string text = R"(HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine
  {
    OFFSET 0 30 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT Head
    {
      OFFSET 0 35 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      End Site
      {
        OFFSET 0 20 0
      }
    }
    JOINT LeftArm
    {
      OFFSET 15 25 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      End Site
      {
        OFFSET 60 0 0
      }
    }
    JOINT RightArm
    {
      OFFSET -15 25 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      End Site
      {
        OFFSET -60 0 0
      }
    }
  }
  JOINT LeftUpLeg
  {
    OFFSET 10 0 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 -95 0
    }
  }
  JOINT RightUpLeg
  {
    OFFSET -10 0 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 -95 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.0333333
)";
  std::string frame = std::to_string(shift_x) + " 95";
  for (int c = 2; c < 24; ++c) frame += " 0";
  return text + frame + "\n" + frame + "\n";
}

struct Image {
  int w = 0, h = 0;
  std::vector<unsigned char> px;
  bool figure(int x, int y) const {  // the body's orange or the head's skin tone, not floor or sky
    const unsigned char* p = &px[(static_cast<size_t>(y) * w + x) * 3];
    return p[0] > 140 && p[0] > p[2] + 60;
  }
};

Image load(const fs::path& p) {
  Image im;
  int n = 0;
  unsigned char* d = stbi_load(p.string().c_str(), &im.w, &im.h, &n, 3);
  if (d) im.px.assign(d, d + static_cast<size_t>(im.w) * im.h * 3), stbi_image_free(d);
  return im;
}

struct Box {
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
  long count = 0;
};

Box figure_box(const Image& im) {
  Box b;
  for (int y = 0; y < im.h; ++y)
    for (int x = 0; x < im.w; ++x)
      if (im.figure(x, y)) b.x0 = std::min(b.x0, x), b.x1 = std::max(b.x1, x), b.y0 = std::min(b.y0, y), b.y1 = std::max(b.y1, y), ++b.count;
  return b;
}

class Viewer : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::temp_dir("viewer");
    xvfb_ = std::make_unique<test::Xvfb>(dir_);
    ASSERT_TRUE(xvfb_->ok()) << "Xvfb did not start: " << test::read_text(dir_ / "xvfb.log");
  }
  void TearDown() override {
    xvfb_.reset();
    fs::remove_all(dir_);
  }
  fs::path dir_;
  std::unique_ptr<test::Xvfb> xvfb_;
};

TEST_F(Viewer, ScreenshotOfAKnownPosePutsTheFigureWhereItBelongs) {
  for (double shift : {0.0, 250.0}) {
    test::write_text(dir_ / "t.bvh", t_pose_bvh(shift));
    const auto r = test::run_d2m("view " + (dir_ / "t.bvh").string() + " --screenshot " + (dir_ / "t.png").string() +
                                 " --no-hud --width 640 --height 360");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const Image im = load(dir_ / "t.png");
    ASSERT_EQ(im.w, 640);
    ASSERT_EQ(im.h, 360);
    const Box b = figure_box(im);
    ASSERT_GT(b.count, 500) << "no figure drawn (shift " << shift << ")";
    // Framed: centred horizontally, standing in the middle band, with room above and below.
    EXPECT_NEAR((b.x0 + b.x1) / 2.0, 320.0, 40.0) << "shift " << shift;
    EXPECT_GT(b.y0, 10);
    EXPECT_LT(b.y1, 350);
    EXPECT_GT(b.y1 - b.y0, 0.4 * 360) << "the figure fills a good part of the height";
    // A T-pose is about as wide as it is tall (arm span 150 cm against 180 cm).
    const double aspect = static_cast<double>(b.x1 - b.x0) / (b.y1 - b.y0);
    EXPECT_GT(aspect, 0.55);
    EXPECT_LT(aspect, 1.1);
    // The arms: figure pixels far left and far right of the centre at shoulder height (upper third).
    const int cx = (b.x0 + b.x1) / 2, arm_y = b.y0 + (b.y1 - b.y0) / 4;
    int left = 0, right = 0;
    for (int y = arm_y - 25; y <= arm_y + 25; ++y)
      for (int x = 0; x < im.w; ++x)
        if (im.figure(x, y)) (x < cx - 60 ? left : x > cx + 60 ? right : left) += (x < cx - 60 || x > cx + 60);
    EXPECT_GT(left, 20);
    EXPECT_GT(right, 20);
    // Between the legs, at knee height, the floor shows through.
    int gap = 0;
    const int knee_y = b.y0 + 3 * (b.y1 - b.y0) / 4;
    for (int x = cx - 3; x <= cx + 3; ++x) gap += !im.figure(x, knee_y);
    EXPECT_EQ(gap, 7);
    // The corners are background.
    EXPECT_FALSE(im.figure(2, 2));
    EXPECT_FALSE(im.figure(637, 2));
  }
}

TEST_F(Viewer, FrameDumpWritesEveryFrame) {
  test::write_text(dir_ / "t.bvh", t_pose_bvh(0));
  const auto r = test::run_d2m("view " + (dir_ / "t.bvh").string() + " --frames " + (dir_ / "frames").string() +
                               " --fps 30 --width 320 --height 180");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir_ / "frames" / "frame_000000.png"));
  EXPECT_TRUE(fs::exists(dir_ / "frames" / "frame_000001.png"));
  EXPECT_FALSE(fs::exists(dir_ / "frames" / "frame_000002.png"));  // 2 frames at 30 fps: 0.067 s
  EXPECT_NE(r.output.find("ffmpeg"), std::string::npos);
}

// For keying the dancer over other video: frames with an alpha channel, transparent away from the
// dancer, opaque on it, no floor.
TEST_F(Viewer, TransparentFramesHaveAlphaZeroAwayFromTheDancerAndOpaqueOnIt) {
  test::write_text(dir_ / "t.bvh", t_pose_bvh(0));
  const auto r = test::run_d2m("view " + (dir_ / "t.bvh").string() + " --frames " + (dir_ / "frames").string() +
                               " --fps 30 --width 640 --height 360 --background transparent");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  int w = 0, h = 0, n = 0;
  unsigned char* d = stbi_load((dir_ / "frames" / "frame_000000.png").string().c_str(), &w, &h, &n, 0);
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(n, 4) << "a PNG with alpha";
  ASSERT_EQ(w, 640);
  long on = 0, opaque_on = 0, off = 0, clear_off = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const unsigned char* p = d + (static_cast<size_t>(y) * w + x) * n;
      const bool figure = p[3] > 0 && p[0] > 140 && p[0] > p[2] + 60;
      if (figure) ++on, opaque_on += p[3] == 255;
      // Away from the dancer: the outer fifth of the picture on each side, and the top rows.
      if (x < w / 5 || x > 4 * w / 5 || y < h / 20) ++off, clear_off += p[3] == 0;
    }
  stbi_image_free(d);
  EXPECT_GT(on, 500) << "the dancer is drawn";
  EXPECT_EQ(opaque_on, on) << "the dancer is opaque";
  EXPECT_EQ(clear_off, off) << "away from the dancer the background is transparent (and there is no floor)";
  // The default background stays opaque RGB, and a bad colour is a clear error.
  const auto rd = test::run_d2m("view " + (dir_ / "t.bvh").string() + " --screenshot " + (dir_ / "o.png").string() + " --background '#102030'");
  ASSERT_EQ(rd.exit_code, 0) << rd.output;
  unsigned char* o = stbi_load((dir_ / "o.png").string().c_str(), &w, &h, &n, 0);
  ASSERT_NE(o, nullptr);
  stbi_image_free(o);
  EXPECT_EQ(n, 3);
  const auto bad = test::run_d2m("view " + (dir_ / "t.bvh").string() + " --screenshot " + (dir_ / "b.png").string() + " --background mauve");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("not a colour"), std::string::npos) << bad.output;
}

// The stage look against the studio look on the same pose: a rim light that puts cool light on the
// dancer's edges, darker contact shadows where the feet meet the floor, and a floor that is a pool of
// light under the dancer fading to a near-black background.
TEST_F(Viewer, StageLookHasARimLightContactShadowsAndAPoolOfLight) {
  test::write_text(dir_ / "t.bvh", t_pose_bvh(0));
  struct Counts {
    long figure = 0, cool = 0;
    int darkest_shadow = 0;
  };
  auto transparent = [&](const std::string& look) {
    const fs::path png = dir_ / (look + ".png");
    const auto r = test::run_d2m("view " + (dir_ / "t.bvh").string() + " --screenshot " + png.string() + " --width 640 --height 360 --background transparent --look " + look);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    int w = 0, h = 0, n = 0;
    unsigned char* d = stbi_load(png.string().c_str(), &w, &h, &n, 4);
    Counts c;
    if (!d) return ADD_FAILURE() << "no " << png, c;
    for (long i = 0; i < static_cast<long>(w) * h; ++i) {
      const unsigned char* p = d + i * 4;
      if (p[3] == 255) ++c.figure, c.cool += p[2] > p[0];
      else c.darkest_shadow = std::max<int>(c.darkest_shadow, p[3]);
    }
    stbi_image_free(d);
    return c;
  };
  const Counts studio = transparent("studio"), stage = transparent("stage");
  std::cout << "[ look ] dancer pixels bluer than red: studio " << studio.cool << " of " << studio.figure << ", stage " << stage.cool
            << " of " << stage.figure << "; darkest shadow alpha: studio " << studio.darkest_shadow << ", stage " << stage.darkest_shadow << "\n";
  ASSERT_GT(studio.figure, 500);
  ASSERT_GT(stage.figure, 500);
  EXPECT_LT(studio.cool, studio.figure / 100) << "the studio's warm figure has no cool light";
  EXPECT_GT(stage.cool, stage.figure / 20) << "the stage's rim light puts cool light on the figure's edges";
  EXPECT_GT(stage.darkest_shadow, studio.darkest_shadow + 20) << "contact shadows under the feet";
  // Opaque: a pool of light on the floor at the dancer's feet, near black far from it.
  const fs::path png = dir_ / "stage-floor.png";
  const auto r = test::run_d2m("view " + (dir_ / "t.bvh").string() + " --screenshot " + png.string() + " --width 640 --height 360 --no-hud --look stage");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  int w = 0, h = 0, n = 0;
  unsigned char* d = stbi_load(png.string().c_str(), &w, &h, &n, 3);
  ASSERT_NE(d, nullptr);
  auto mean = [&](int x0, int y0, int x1, int y1) {
    double sum = 0;
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x)
        for (int k = 0; k < 3; ++k) sum += d[(static_cast<size_t>(y) * w + x) * 3 + k];
    return sum / (3.0 * (x1 - x0) * (y1 - y0));
  };
  const double corners = (mean(0, 0, w / 10, h / 10) + mean(w - w / 10, 0, w, h / 10)) / 2;
  const double pool = std::max(mean(w / 5, 8 * h / 10, 2 * w / 5, 9 * h / 10), mean(3 * w / 5, 8 * h / 10, 4 * w / 5, 9 * h / 10));
  stbi_image_free(d);
  std::cout << "[ look ] stage brightness: top corners " << corners << ", floor beside the feet " << pool << "\n";
  EXPECT_LT(corners, 10.0) << "a near-black background";
  EXPECT_GT(pool, corners + 15.0) << "the floor around the dancer is lit";
  const auto bad = test::run_d2m("view " + (dir_ / "t.bvh").string() + " --screenshot " + (dir_ / "b.png").string() + " --look disco");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("not a look"), std::string::npos) << bad.output;
}

TEST_F(Viewer, LiveViewDrawsWithoutHoldingUpTheEngine) {
  ASSERT_EQ(test::run_d2m("demo-song -o " + (dir_ / "s.wav").string()).exit_code, 0);
  const auto r = test::run_d2m("live --motions builtin --file " + (dir_ / "s.wav").string() + " --view --duration 3 --record " + (dir_ / "r.bvh").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string bvh = test::read_text(dir_ / "r.bvh");
  EXPECT_NEAR(std::stol(bvh.substr(bvh.find("Frames: ") + 8)), 300, 3) << "a full 100 Hz stream while drawing";
}

TEST_F(Viewer, BadInputAndNoDisplayAreClearErrors) {
  test::write_text(dir_ / "bad.bvh", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n");
  auto r = test::run_d2m("view " + (dir_ / "bad.bvh").string() + " --screenshot " + (dir_ / "x.png").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("bad.bvh:"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "x.png"));
  test::write_text(dir_ / "t.bvh", t_pose_bvh(0));
  test::write_text(dir_ / "song.wav", "RIFF this is not audio");
  r = test::run_d2m("view " + (dir_ / "t.bvh").string() + " --audio " + (dir_ / "song.wav").string() + " --screenshot " + (dir_ / "x.png").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "x.png"));
  r = test::run_d2m("view " + (dir_ / "t.bvh").string() + " --screenshot " + (dir_ / "y.png").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string saved = std::getenv("DISPLAY");
  ::unsetenv("DISPLAY");
  r = test::run_d2m("view " + (dir_ / "t.bvh").string() + " --screenshot " + (dir_ / "z.png").string());
  ::setenv("DISPLAY", saved.c_str(), 1);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("no display"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "z.png"));
}

}  // namespace
}  // namespace d2m
