#include "abstraction/motion_model_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

namespace hrisk::abstraction {
namespace {

using nlohmann::json;

MotionModelFile small_model() {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> u(0.0, 0.3);
  std::uniform_real_distribution<double> speed(0.05, 2.0);
  std::vector<Transition> ts;
  for (std::size_t i = 0; i < 2000; ++i) {
    const double s = speed(rng);
    ts.push_back({s, u(rng), u(rng), u(rng), u(rng), s < 0.1, i / 20});
  }
  MotionModelFitOptions o;
  o.counts = {2, 2, 1};
  o.min_samples = 300;
  MotionModelFile m;
  m.fit = fit_motion_model(ts, 0.4, o);
  m.inputs = {{"a.txt", TrajectoryFormat::ethucy, std::string(64, 'a'), 10, 2}};
  m.generator = "test";
  return m;
}

const std::string& model_text() {
  static const std::string text = motion_model_json(small_model());
  return text;
}

TEST(MotionModelFile, RoundTrips) {
  const MotionModelFile m = small_model();
  const MotionModelLoad r = parse_motion_model("m.json", motion_model_json(m));
  ASSERT_TRUE(r.model) << r.error;
  const MotionModelFit& a = m.fit;
  const MotionModelFit& b = r.model->fit;
  EXPECT_EQ(b.dt, a.dt);
  EXPECT_EQ(b.edges.speed, a.edges.speed);
  EXPECT_EQ(b.edges.a_par, a.edges.a_par);
  ASSERT_EQ(b.pdfs.size(), a.pdfs.size());
  for (std::size_t i = 0; i < a.pdfs.size(); ++i) {
    EXPECT_EQ(b.pdfs[i].id, a.pdfs[i].id);
    const auto& ka = a.pdfs[i].a_perp.kernels.pdf.kernels();
    const auto& kb = b.pdfs[i].a_perp.kernels.pdf.kernels();
    ASSERT_EQ(ka.size(), kb.size());
    for (std::size_t j = 0; j < ka.size(); ++j) {
      EXPECT_EQ(ka[j].centre, kb[j].centre);
      EXPECT_EQ(ka[j].width, kb[j].width);
      EXPECT_DOUBLE_EQ(ka[j].weight, kb[j].weight);
    }
    EXPECT_EQ(b.pdfs[i].a_par.kernels_selected, a.pdfs[i].a_par.kernels_selected);
    EXPECT_EQ(b.pdfs[i].a_par.pmf.counts, a.pdfs[i].a_par.pmf.counts);
  }
  for (std::size_t c = 0; c < a.cells.size(); ++c) EXPECT_EQ(b.cells[c].pdf, a.cells[c].pdf);
  EXPECT_EQ(b.standing_pdf, a.standing_pdf);
  ASSERT_EQ(r.model->inputs.size(), 1u);
  EXPECT_EQ(r.model->inputs[0].sha256, std::string(64, 'a'));
  // Writing what was read gives the same text.
  EXPECT_EQ(motion_model_json(*r.model), motion_model_json(m));
  EXPECT_NO_THROW(models::HumanMotionModel{to_parameters(b, PdfChoice::selected)});
}

// Each bad file is refused with the JSON path of the problem.
std::string error_after(void (*edit)(json&)) {
  json j = json::parse(model_text());
  edit(j);
  const MotionModelLoad r = parse_motion_model("m.json", j.dump());
  EXPECT_FALSE(r.model);
  return r.error;
}

TEST(MotionModelFile, MissingField) {
  EXPECT_EQ(error_after([](json& j) { j.erase("dt"); }), "m.json: error: $.dt: missing field");
  EXPECT_EQ(error_after([](json& j) { j["pdfs"][1]["a_perp"].erase("gaussian"); }),
            "m.json: error: $.pdfs[1].a_perp.gaussian: missing field");
}

TEST(MotionModelFile, NegativeWidth) {
  EXPECT_EQ(error_after([](json& j) {
              j["pdfs"][0]["a_par"]["three_kernels"]["kernels"][1]["width"] = -0.1;
            }),
            "m.json: error: $.pdfs[0].a_par.three_kernels.kernels[1].width: must be > 0 (found "
            "-0.1)");
}

TEST(MotionModelFile, WeightsMustSumToOne) {
  EXPECT_EQ(error_after([](json& j) {
              for (auto& k : j["pdfs"][0]["a_par"]["three_kernels"]["kernels"]) k["weight"] = 0.25;
            }),
            "m.json: error: $.pdfs[0].a_par.three_kernels.kernels: the weights sum to 0.75, not 1");
}

TEST(MotionModelFile, OtherErrors) {
  EXPECT_EQ(error_after([](json& j) { j["version"] = 2; }),
            "m.json: error: $.version: unsupported version 2 (this hrisk reads version 1)");
  EXPECT_EQ(error_after([](json& j) { j["format"] = "x"; }),
            "m.json: error: $.format: expected \"hrisk-motion-model\", found \"x\"");
  EXPECT_EQ(error_after([](json& j) { j["cells"][0]["pdf"] = "nope"; }),
            "m.json: error: $.cells[0].pdf: no pdf with id \"nope\"");
  EXPECT_EQ(error_after([](json& j) { j["dt"] = "0.4"; }),
            "m.json: error: $.dt: expected a number, found \"0.4\"");
  EXPECT_EQ(error_after([](json& j) {
              j["pdfs"][0]["a_par"]["gaussian"]["kernels"].push_back(
                  {{"weight", 0.0}, {"centre", 0.0}, {"width", 1.0}});
            }),
            "m.json: error: $.pdfs[0].a_par.gaussian.kernels: a Gaussian has exactly one "
            "kernel, found 2");
  EXPECT_EQ(error_after([](json& j) {
              j["bins"]["speed"] = {1.0, 0.5};
            }),
            "m.json: error: $.bins.speed[1]: bin edges must be strictly increasing");
  EXPECT_EQ(error_after([](json& j) { j["cells"].erase(0); }).substr(0, 29),
            "m.json: error: $.cells: the b");
}

TEST(MotionModelFile, InvalidJsonAndMissingFile) {
  const MotionModelLoad r = parse_motion_model("m.json", "{\"format\": ");
  EXPECT_FALSE(r.model);
  EXPECT_EQ(r.error.rfind("m.json: error: not valid JSON: ", 0), 0u) << r.error;
  EXPECT_EQ(load_motion_model("/nonexistent/m.json").error,
            "/nonexistent/m.json: error: cannot open the file");
}

TEST(MotionModelFile, RefusesADeviceAndAFileAbove256Mebibytes) {
  EXPECT_EQ(load_motion_model("/dev/zero").error,
            "/dev/zero: error: not a regular file or a pipe (a character device)");
  const auto big = std::filesystem::temp_directory_path() / "hrisk-h5-big-model.json";
  std::ofstream(big) << "{}";
  std::filesystem::resize_file(big, (std::size_t{256} << 20) + 1);  // sparse: no disk
  const auto error = load_motion_model(big.string()).error;
  std::filesystem::remove(big);
  EXPECT_EQ(error, big.string() +
                       ": error: the file holds more than 256 MiB, the limit for this input; is it "
                       "the right file?");
}

}  // namespace
}  // namespace hrisk::abstraction
