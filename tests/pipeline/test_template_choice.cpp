// --template auto over the whole sewn library: garment pictures drawn here (outlines of their own,
// not the library's patterns) at random proportions, framing, margins, image aspect and colours,
// keyed out of their background, and the kind chosen by silhouette features.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "gg/core/errors.h"
#include "gg/guide/segment.h"
#include "gg/pipeline/silhouette_features.h"
#include "gg/pipeline/template_library.h"

namespace {

using Pt = cv::Point2d;

struct Drawn {
  std::string kind;
  std::set<std::string> accepted;  // library garments that count as right
  std::vector<Pt> right;           // right half, centre top to centre bottom (y down, about cm)
};

// Front outlines of flat-lay product photos, right half only (mirrored about x = 0); as in a
// photo, the back neckline shows through the front's. Hand-drawn here, not taken from the
// library's patterns: sleeves hang at their own angles (long sleeves steeper than any kimono
// sleeve of the library), a hood, a collar, thin straps, a front left open.
std::vector<Drawn> drawings() {
  const std::set<std::string> tee = {"t-shirt", "polo-shirt"}, longsleeve = {"long-sleeve-shirt", "open-jacket"};
  return {
      {"tank top", {"tank"}, {{0, 6}, {8, 0}, {13, 0}, {15, 12}, {22, 20}, {23, 64}, {0, 65}}},
      {"racer tank", {"tank"}, {{0, 9}, {6, 0}, {10, 0}, {11, 9}, {19, 21}, {21, 44}, {22, 62}, {0, 63}}},
      {"t-shirt", tee, {{0, 3}, {9, 0}, {21, 3}, {41, 18}, {34, 31}, {25, 24}, {26, 70}, {0, 70}}},
      {"boxy tee", tee, {{0, 3}, {9, 0}, {23, 3}, {40, 14}, {35, 26}, {27, 20}, {28, 52}, {0, 52}}},
      {"polo", tee, {{0, 2}, {4, 0}, {8, -1}, {11, 1}, {21, 3}, {40, 19}, {33, 31}, {25, 25}, {26, 72}, {0, 72}}},
      {"long sleeve", longsleeve, {{0, 3}, {9, 0}, {21, 3}, {31, 25}, {40, 52}, {33, 56}, {25, 30}, {25, 72}, {0, 72}}},
      {"cardigan", {"open-jacket", "long-sleeve-shirt"},
       {{0, 3}, {9, 0}, {23, 3}, {33, 26}, {42, 58}, {35, 61}, {27, 31}, {28, 70}, {3, 70}, {0, 66}}},
      {"open cardigan", {"open-jacket", "long-sleeve-shirt"},
       {{0, 3}, {8, 0}, {22, 3}, {30, 24}, {37, 60}, {31, 63}, {26, 30}, {27, 74}, {6, 75}, {0, 64}}},
      {"hoodie", longsleeve,
       {{0, 0}, {8, 1}, {12, 8}, {11, 16}, {23, 19}, {33, 40}, {41, 73}, {34, 76}, {27, 46}, {27, 88}, {0, 88}}},
      {"slip dress", {"sleeveless-dress"}, {{0, 8}, {6, 0}, {8, 0}, {10, 10}, {17, 18}, {17, 45}, {29, 104}, {0, 107}}},
      {"sundress", {"sleeveless-dress"}, {{0, 9}, {7, 0}, {10, 0}, {12, 12}, {19, 19}, {18, 40}, {33, 100}, {0, 102}}},
      {"t-shirt dress", {"t-shirt-dress"}, {{0, 3}, {9, 0}, {21, 3}, {38, 16}, {33, 28}, {25, 23}, {27, 60}, {33, 96}, {0, 97}}},
      {"shorts", {"shorts"}, {{0, 0}, {22, 0}, {25, 18}, {28, 45}, {5, 47}, {0, 30}}},
      {"denim shorts", {"shorts"}, {{0, 0}, {21, 0}, {24, 12}, {27, 31}, {7, 33}, {0, 22}}},
      {"trousers", {"pants"}, {{0, 0}, {22, 0}, {25, 18}, {22, 100}, {8, 100}, {2, 32}, {0, 29}}},
      {"pencil skirt", {"straight-skirt"}, {{0, 0}, {19, 0}, {25, 18}, {24, 60}, {0, 60}}},
      {"a-line skirt", {"a-line-skirt"}, {{0, 0}, {18, 0}, {28, 30}, {40, 66}, {20, 70}, {0, 71}}},
      {"poncho", {"poncho"}, {{0, 3}, {12, 0}, {58, 12}, {60, 75}, {0, 75}}},
      // Harder ones: what segmentation and real products do to the outline.
      {"thin-strap racer tank", {"tank"}, {{0, 10}, {5, 0}, {7, 0}, {8, 10}, {18, 22}, {20, 44}, {21, 62}, {0, 63}}},
      {"wide-strap tank", {"tank"}, {{0, 12}, {7, 0}, {15, 0}, {16, 10}, {22, 18}, {23, 45}, {24, 64}, {0, 65}}},
      {"slip dress, straps lost", {"sleeveless-dress"}, {{0, 3}, {8, 0}, {17, 1}, {16, 24}, {31, 84}, {0, 86}}},
      {"strapless midi dress", {"sleeveless-dress"}, {{0, 1}, {16, 0}, {15, 28}, {24, 70}, {0, 71}}},
      {"buttoned cardigan", {"open-jacket", "long-sleeve-shirt"},
       {{0, 12}, {9, 0}, {23, 3}, {32, 26}, {40, 60}, {33, 62}, {27, 32}, {27, 70}, {0, 70}}},
      {"long t-shirt", tee, {{0, 3}, {9, 0}, {22, 3}, {38, 10}, {35, 22}, {26, 20}, {27, 80}, {0, 80}}},
      {"shorts, gap closed", {"shorts"}, {{0, 0}, {22, 0}, {25, 18}, {28, 45}, {3, 46}, {0, 40}}},
      {"culottes", {"shorts"}, {{0, 0}, {20, 0}, {27, 20}, {34, 50}, {3, 51}, {0, 44}}},
      {"long sleeve, arms down", longsleeve,
       {{0, 3}, {9, 0}, {21, 3}, {28, 22}, {31, 62}, {27, 63}, {25.5, 30}, {25.5, 72}, {0, 72}}},
  };
}

struct Framing {
  bool shadow = false;  // a soft drop shadow to the lower right, as under a studio light
  double tilt_deg = 0;  // the garment laid slightly askew
  // Photo-like: a graded, vignetted background, a fabric print (stripes, checks or a weave) with
  // folds, the drop shadow, sensor noise and a slight perspective (the camera not square on).
  bool photo = false;
};

// The drawing with its proportions jittered, framed with random margins (so off-centre) in an
// image of random aspect, in random colours on a plain light background.
cv::Mat draw(const Drawn& d, std::mt19937& rng, const Framing& framing = {}) {
  std::uniform_real_distribution<double> u(0, 1);
  const double sx = 0.9 + 0.2 * u(rng), sy = 0.9 + 0.2 * u(rng);
  std::vector<Pt> right;
  for (const Pt& p : d.right) right.emplace_back(p.x * sx * (0.97 + 0.06 * u(rng)), p.y * sy * (0.97 + 0.06 * u(rng)));
  right.front().x = right.back().x = 0;
  std::vector<Pt> outline = right;
  for (auto it = right.rbegin() + 1; it + 1 != right.rend(); ++it) outline.emplace_back(-it->x, it->y);
  const double t = framing.tilt_deg * CV_PI / 180;
  for (Pt& p : outline) p = Pt(std::cos(t) * p.x - std::sin(t) * p.y, std::sin(t) * p.x + std::cos(t) * p.y);
  cv::Rect2d box = cv::boundingRect(std::vector<cv::Point2f>(outline.begin(), outline.end()));
  const int height = 240 + static_cast<int>(80 * u(rng));
  const double aspect = 0.6 + 1.0 * u(rng);  // image width / height
  const int width = static_cast<int>(height * aspect);
  // Margins: 4% to 25% of the image on each side, the garment scaled to fit inside them.
  const double ml = 0.04 + 0.21 * u(rng), mr = 0.04 + 0.21 * u(rng), mt = 0.04 + 0.21 * u(rng), mb = 0.04 + 0.21 * u(rng);
  const double s = std::min(width * (1 - ml - mr) / box.width, height * (1 - mt - mb) / box.height);
  const double ox = width * ml + 0.5 * (width * (1 - ml - mr) - s * box.width), oy = height * mt;
  const cv::Scalar bg(215 + 40 * u(rng), 215 + 40 * u(rng), 215 + 40 * u(rng));
  const cv::Scalar fg(30 + 150 * u(rng), 30 + 150 * u(rng), 30 + 150 * u(rng));
  cv::Mat img(height, width, CV_8UC3, bg);
  std::vector<cv::Point> poly;
  for (const Pt& p : outline) poly.emplace_back(int(ox + s * (p.x - box.x)), int(oy + s * (p.y - box.y)));
  if (framing.shadow) {
    // Darker than the background by up to a quarter, blurred; its core is dark enough to be
    // keyed in with the garment along the lower right edges.
    cv::Mat shade(height, width, CV_32F, cv::Scalar(0));
    std::vector<cv::Point> moved;
    const int dx = std::max(2, width / 60), dy = std::max(2, height / 50);
    for (const cv::Point& p : poly) moved.emplace_back(p.x + dx, p.y + dy);
    cv::fillPoly(shade, std::vector<std::vector<cv::Point>>{moved}, cv::Scalar(0.25));
    cv::GaussianBlur(shade, shade, cv::Size(0, 0), std::max(1.5, height / 120.0));
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) img.at<cv::Vec3b>(y, x) *= 1.0 - shade.at<float>(y, x);
  }
  if (!framing.photo) {
    cv::fillPoly(img, std::vector<std::vector<cv::Point>>{poly}, fg, cv::LINE_AA);
    return img;
  }
  // Background: a vertical grade and a vignette (darker corners), under the shadow drawn above.
  const double grade = 25 * u(rng);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const double dx = 2.0 * x / width - 1, dy = 2.0 * y / height - 1;
      img.at<cv::Vec3b>(y, x) *= 1.0 - (grade * y / height + 12 * (dx * dx + dy * dy)) / 255.0;
    }
  cv::Mat cover = cv::Mat::zeros(height, width, CV_8U);
  cv::fillPoly(cover, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(255), cv::LINE_AA);
  const int print = static_cast<int>(3 * u(rng));
  const cv::Scalar fg2(30 + 200 * u(rng), 30 + 200 * u(rng), 30 + 200 * u(rng));
  const double period = std::max(4.0, height / (12 + 20 * u(rng))), fold_phase = 6.3 * u(rng);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const double a = cover.at<uchar>(y, x) / 255.0;
      if (a <= 0) continue;
      const bool alt = print == 0   ? int(y / period) % 2 == 0
                       : print == 1 ? (int(x / period) + int(y / period)) % 2 == 0
                                    : ((x + y) % 4 < 2) != ((x - y + 4 * height) % 4 < 2);
      const cv::Scalar& c = alt ? fg : fg2;
      // Folds: soft diagonal bands of shade.
      const double shade = 0.82 + 0.18 * std::sin(fold_phase + 9.0 * (x + 0.5 * y) / height);
      cv::Vec3b& px = img.at<cv::Vec3b>(y, x);
      for (int ch = 0; ch < 3; ++ch) px[ch] = cv::saturate_cast<uchar>((1 - a) * px[ch] + a * shade * c[ch]);
    }
  // A slight perspective: each corner moved by up to 3% of the image.
  const std::vector<cv::Point2f> from = {{0, 0}, {float(width), 0}, {float(width), float(height)}, {0, float(height)}};
  std::vector<cv::Point2f> to = from;
  for (cv::Point2f& p : to) p += cv::Point2f(float((u(rng) - 0.5) * 0.06 * width), float((u(rng) - 0.5) * 0.06 * height));
  cv::Mat warped;
  cv::warpPerspective(img, warped, cv::getPerspectiveTransform(from, to), img.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  cv::Mat noise(warped.size(), CV_16SC3);
  cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(4));
  warped.convertTo(warped, CV_16SC3);
  warped += noise;
  warped.convertTo(img, CV_8UC3);
  return img;
}

// The garment's mask by keying out the plain background (the corner colour). segment_garment is
// not used here: it closes the gap between trouser legs (GrabCut), which is its concern, not the
// choice's; the choice takes whatever mask --mask or the segmenter gives.
cv::Mat segmented(const cv::Mat& img) {
  cv::Mat diff;
  cv::absdiff(img, cv::Scalar(img.at<cv::Vec3b>(0, 0)), diff);
  cv::Mat gray;
  cv::transform(diff, gray, cv::Matx13f(1, 1, 1));
  return gray > 60;
}

// The mask as generate makes it: the real segmenter (keying, GrabCut) on the photo-like picture.
cv::Mat segmented_photo(const cv::Mat& img) {
  gg::GarmentImage image;
  image.bgr = img;
  image.path = "photo.png";
  return gg::segment_garment(image).mask;
}

TEST(TemplateChoice, FeaturesSurviveFraming) {
  // The same drawing framed two ways has nearly the same features; a different kind does not.
  std::mt19937 a(1), b(2), c(3);
  const auto d = drawings();
  const auto find = [&](const std::string& kind) {
    return *std::find_if(d.begin(), d.end(), [&](const Drawn& x) { return x.kind == kind; });
  };
  const auto fa = gg::silhouette_features(segmented(draw(find("t-shirt"), a)));
  const auto fb = gg::silhouette_features(segmented(draw(find("t-shirt"), b)));
  const auto fc = gg::silhouette_features(segmented(draw(find("trousers"), c)));
  EXPECT_LT(gg::feature_distance(fa, fb), 0.5 * gg::feature_distance(fa, fc));
  EXPECT_GT(fa.symmetry, 0.9);
  EXPECT_EQ(fa.leg_gap, 0.0);
  EXPECT_GT(fc.leg_gap, 0.5);  // trousers: the legs part over most of the height
  EXPECT_GT(fa.sleeve_reach, 0.2);  // short sleeves apart from the body down to the armpits
  EXPECT_LT(fa.sleeve_reach, 0.5);
  EXPECT_EQ(fc.sleeve_reach, 0.0);
  const auto fl = gg::silhouette_features(segmented(draw(find("long sleeve"), a)));
  EXPECT_GT(fl.sleeve_reach, 0.6);  // long sleeves hang to near the hem
  // Arms down against the body, the gap closed as GrabCut closes it: no sleeve reach, but the
  // sleeves still end low.
  const auto closed = [](const cv::Mat& m) {
    cv::Mat out;
    cv::morphologyEx(m, out, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(9, 9)));
    return out;
  };
  const auto fd = gg::silhouette_features(closed(segmented(draw(find("long sleeve, arms down"), a))));
  EXPECT_EQ(fd.sleeve_reach, 0.0);
  EXPECT_GT(fd.sleeve_end, 0.75);
  EXPECT_GT(fa.sleeve_end, 0.2);
  EXPECT_LT(fa.sleeve_end, 0.5);
  EXPECT_EQ(fc.sleeve_end, 0.0);
  // Shorts whose legs touch: hardly a leg gap, but a crotch notch; none on a skirt.
  const auto fs = gg::silhouette_features(closed(segmented(draw(find("shorts, gap closed"), b))));
  const auto fk = gg::silhouette_features(segmented(draw(find("pencil skirt"), b)));
  const auto fo = gg::silhouette_features(segmented(draw(find("shorts"), b)));
  EXPECT_GT(fo.leg_gap, 0.2);
  EXPECT_LT(fs.leg_gap, 0.1);
  EXPECT_GT(fs.hem_dip, 0.05);
  EXPECT_LT(fk.hem_dip, 0.02);
  // Tops against dresses: a T-shirt's length is about 1.3-1.6 chest widths, a sundress's over 2;
  // the sundress flares, the T-shirt does not; the underarm lies about a third of the way down a
  // T-shirt, a fifth down a dress, at the top of a skirt.
  const auto fe = gg::silhouette_features(segmented(draw(find("sundress"), c)));
  EXPECT_LT(fa.length_ratio, 0.55);
  EXPECT_GT(fe.length_ratio, 0.7);
  EXPECT_LT(fa.flare, 1.1);
  EXPECT_GT(fe.flare, 1.2);
  EXPECT_NEAR(fa.armhole, 0.33, 0.08);
  EXPECT_NEAR(fe.armhole, 0.2, 0.08);
  EXPECT_LT(fk.armhole, 0.1);
}

TEST(TemplateChoice, ThinStrapsAndHangingSleevesAreComparedBothWays) {
  // A slip dress's straps cut away leave its bodice; a shirt's sleeves swung down hang lower.
  // A bodice 100 px wide and 120 tall under two straps 4 px wide and 40 tall.
  cv::Mat slip = cv::Mat::zeros(200, 140, CV_8U);
  cv::rectangle(slip, cv::Rect(20, 60, 100, 120), cv::Scalar(255), cv::FILLED);
  cv::rectangle(slip, cv::Rect(40, 20, 4, 40), cv::Scalar(255), cv::FILLED);
  cv::rectangle(slip, cv::Rect(96, 20, 4, 40), cv::Scalar(255), cv::FILLED);
  const auto with = gg::silhouette_features(slip), without = gg::silhouette_features(gg::without_thin_straps(slip));
  EXPECT_NEAR(with.aspect, std::log(160.0 / 100), 0.03);
  EXPECT_NEAR(without.aspect, std::log(120.0 / 100), 0.03);
  EXPECT_NEAR(without.top_width, 1.0, 0.02);
  // A bodice that is all there is stays as it is.
  EXPECT_NEAR(gg::silhouette_features(gg::without_thin_straps(slip(cv::Rect(0, 60, 140, 140)))).aspect, std::log(120.0 / 100), 0.03);
  const auto& tee = *gg::templates::find_garment("long-sleeve-shirt");
  const cv::Mat front = gg::pattern_front_mask(gg::templates::make_pattern(tee), 200);
  const auto spread = gg::silhouette_features(front), hanging = gg::silhouette_features(gg::lower_sleeves(front, 40));
  EXPECT_GT(hanging.sleeve_end, spread.sleeve_end + 0.1);
  EXPECT_GT(hanging.aspect, spread.aspect + 0.3);  // narrower for the sleeves' spread
  EXPECT_NEAR(cv::countNonZero(gg::lower_sleeves(front, 40)), cv::countNonZero(front), 0.2 * cv::countNonZero(front));  // turned, not lost
}

// The bar: the right kind for at least 9 in 10 of the drawn garments (27 kinds), over three
// rounds of random proportions and framing: keyed on a plain background; keyed with a drop shadow
// and laid askew; and photo-like (graded background, printed fabric with folds, shadow, noise,
// slight perspective) through the real segmenter (keying + GrabCut), as generate does it.
TEST(TemplateChoice, PicksTheRightKindForNineInTenDrawnGarments) {
  std::mt19937 rng(2024);
  int right = 0, total = 0;
  std::string misses;
  for (int round = 0; round < 3; ++round)
    for (const Drawn& d : drawings()) {
      Framing framing;
      framing.shadow = round >= 1;
      if (round >= 1) framing.tilt_deg = std::uniform_real_distribution<double>(-4, 4)(rng);
      framing.photo = round == 2;
      const cv::Mat image = draw(d, rng, framing);
      const cv::Mat picture = framing.photo ? segmented_photo(image) : segmented(image);
      const auto ranking = gg::rank_library_templates(picture);
      ASSERT_GE(ranking.size(), 12u);
      EXPECT_GT(ranking[0].score, 0.0);
      EXPECT_LE(ranking[0].score, 1.0);
      EXPECT_GE(ranking[0].score, ranking[1].score);
      ++total;
      if (d.accepted.count(ranking[0].name)) {
        ++right;
      } else {
        misses += d.kind + " (round " + std::to_string(round) + ") -> " + ranking[0].name + " (" +
                  std::to_string(ranking[0].score) + ", then " + ranking[1].name + " " + std::to_string(ranking[1].score) + "); ";
      }
    }
  EXPECT_GE(total, 60);
  EXPECT_GE(10 * right, 9 * total) << right << " of " << total << " right; " << misses;
  std::printf("template choice: %d of %d right; %s\n", right, total, misses.c_str());
}

// Tank tops whose armholes curve gradually from a wide strap down to the side (a muscle tank) or
// sit deep in a short body (a cropped tank, shorter than the library's tank): no step in the
// width marks the armhole, and the body is wider than tall. Still tanks, not skirts or a poncho.
TEST(TemplateChoice, TanksWithGraduallyCurvedArmholesAndCroppedOnes) {
  const std::vector<Drawn> tanks = {
      {"muscle tank",
       {"tank"},
       {{0, 9}, {6.5, 0}, {15.5, 0}, {17, 12}, {23.5, 28}, {23.5, 38}, {24.5, 66}, {0, 67}}},
      {"cropped tank",
       {"tank"},
       {{0, 9}, {7, 0}, {12, 0}, {13.5, 8}, {21, 19}, {21.5, 30}, {22, 40}, {0, 41}}},
      {"wide cropped tank",
       {"tank"},
       {{0, 10}, {7, 0}, {11, 0}, {12.5, 8}, {23, 18}, {23.5, 26}, {24, 35}, {0, 36}}},
  };
  std::mt19937 rng(31);
  for (const Drawn& d : tanks)
    for (const bool photo : {false, true}) {
      Framing framing;
      framing.photo = photo;
      const cv::Mat image = draw(d, rng, framing);
      const cv::Mat mask = photo ? segmented_photo(image) : segmented(image);
      const auto f = gg::silhouette_features(gg::upright_silhouette(mask));
      EXPECT_GT(f.armhole, 0.2) << d.kind
                                << (photo ? " (photo)"
                                          : "");  // found below the straps, not at the top
      const auto ranking = gg::rank_library_templates(mask);
      EXPECT_EQ(ranking[0].name, "tank") << d.kind << (photo ? " (photo)" : "") << " -> "
                                         << ranking[0].name << ", then " << ranking[1].name;
    }
  // A skirt has no neckline: its widening from the waist is no armhole.
  std::mt19937 rng2(32);
  const auto d = drawings();
  const auto skirt =
      *std::find_if(d.begin(), d.end(), [](const Drawn& x) { return x.kind == "a-line skirt"; });
  EXPECT_LT(gg::silhouette_features(segmented(draw(skirt, rng2))).armhole, 0.1);
}

// Legs that touch, their gap closed by segmentation (GrabCut fills a thin slit) except for a
// notch at the crotch, and a crotch slit beside a slanted hem, which crosses the bottom rows three
// times without being sleeves.
TEST(TemplateChoice, LegsWhoseGapTheMaskClosed) {
  const auto closed = [](const cv::Mat& m) {
    cv::Mat out;
    cv::morphologyEx(m, out, cv::MORPH_CLOSE,
                     cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(9, 9)));
    return out;
  };
  const Drawn touching{
      "wide trousers, legs touching",
      {"pants"},
      {{0, 0}, {22, 0}, {26, 18}, {27, 60}, {29, 100}, {4, 100}, {1.5, 95}, {0.5, 40}, {0, 28}}};
  std::mt19937 rng(41);
  for (int i = 0; i < 2; ++i) {
    const cv::Mat mask = closed(segmented(draw(touching, rng)));
    const auto f = gg::silhouette_features(mask);
    EXPECT_LT(f.leg_gap, 0.2);  // the gap is mostly gone, a notch remains
    EXPECT_GT(f.hem_dip, 0.04);
    const auto ranking = gg::rank_library_templates(mask);
    EXPECT_EQ(ranking[0].name, "pants") << ranking[0].name << " " << ranking[0].score << ", then "
                                        << ranking[1].name << " " << ranking[1].score;
  }
  // Segmentation closes gaps and never opens one: a template parting its legs more than a picture
  // that shows a crotch notch costs a fraction of what the same difference costs the other way.
  gg::SilhouetteFeatures closed_legs, parted;
  closed_legs.hem_dip = 0.05;
  parted.leg_gap = 0.6;
  parted.hem_dip = 0.6;
  EXPECT_LT(gg::feature_distance(closed_legs, parted),
            0.5 * gg::feature_distance(parted, closed_legs));
  gg::SilhouetteFeatures flat = closed_legs;  // no notch: no crotch seen, the gap counts in full
  flat.hem_dip = 0;
  parted.hem_dip = 0;
  EXPECT_NEAR(gg::feature_distance(flat, parted), gg::feature_distance(parted, flat), 1e-12);
  // Shorts: their legs closed but for a slit 3 px wide in the bottom 8%, the hem slanting by 8% of
  // the height across (the picture slightly askew), with a ragged edge beside the slit.
  cv::Mat shorts = cv::Mat::zeros(130, 170, CV_8U);
  std::vector<cv::Point> outline = {{10, 5}, {160, 5}, {165, 110}, {5, 100}};
  cv::fillPoly(shorts, std::vector<std::vector<cv::Point>>{outline}, cv::Scalar(255));
  cv::rectangle(shorts, cv::Rect(84, 94, 3, 20), cv::Scalar(0), cv::FILLED);
  cv::rectangle(shorts, cv::Rect(92, 100, 2, 20), cv::Scalar(0), cv::FILLED);
  const auto fs = gg::silhouette_features(shorts);
  EXPECT_EQ(fs.sleeve_reach,
            0.0);  // no sleeves: the runs beside the slit are no body between two arms
  EXPECT_LT(fs.arm_gap, 0.02);
}

TEST(TemplateChoice, FitsProportionsFromTheSilhouette) {
  // A long-legged and a short-legged pair of shorts: the fitted length follows the picture.
  Drawn shortish{"shorts", {"shorts"}, {{0, 0}, {22, 0}, {25, 16}, {28, 36}, {5, 38}, {0, 28}}};
  Drawn longish{"shorts", {"shorts"}, {{0, 0}, {22, 0}, {25, 18}, {28, 58}, {6, 60}, {0, 28}}};
  std::mt19937 rng(7);
  const auto a = gg::rank_library_templates(segmented(draw(shortish, rng)));
  const auto b = gg::rank_library_templates(segmented(draw(longish, rng)));
  ASSERT_EQ(a[0].name, "shorts");
  ASSERT_EQ(b[0].name, "shorts");
  EXPECT_LT(a[0].parameters.at("length") + 5, b[0].parameters.at("length"));
}

TEST(TemplateChoice, UprightUndoesATilt) {
  // A tilted drawing turned upright recovers most of the straight one's symmetry (the rest is
  // lost to resampling and the one-degree steps).
  std::mt19937 a(5), b(5);
  const auto d = drawings();
  const cv::Mat straight = segmented(draw(d[2], a)), tilted = segmented(draw(d[2], b, {false, 5.0}));
  const auto fs = gg::silhouette_features(straight), ft = gg::silhouette_features(tilted);
  const auto fu = gg::silhouette_features(gg::upright_silhouette(tilted));
  EXPECT_LT(ft.symmetry, fs.symmetry - 0.03);
  EXPECT_GT(fu.symmetry - ft.symmetry, 0.6 * (fs.symmetry - ft.symmetry)) << ft.symmetry << " " << fu.symmetry << " " << fs.symmetry;
}

TEST(TemplateChoice, PatternFrontMaskKeepsTheGarmentsAspect) {
  const auto& k = *gg::templates::find_garment("pants");
  const cv::Mat m = gg::pattern_front_mask(gg::templates::make_pattern(k), 200);
  EXPECT_EQ(m.rows, 200);
  const cv::Rect box = cv::boundingRect(m);
  // 102 cm long, about 2 * (hip / 4 + 2) = 54 cm wide.
  EXPECT_NEAR(double(box.height) / box.width, 102.0 / 54.0, 0.2);
  EXPECT_THROW(gg::rank_library_templates(cv::Mat::zeros(50, 50, CV_8U)), gg::InvalidInputError);
}

}  // namespace
