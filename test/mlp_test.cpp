#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/common/files.h"
#include "sonar_nn_mapping/nn/mlp.h"
#include "sonar_nn_mapping/nn/sensor_net.h"
#include "sonar_nn_mapping/sensor/robot_config.h"
#include "test_util.h"

namespace sonar_nn {
namespace {

TEST(Mlp, BackpropMatchesFiniteDifferences) {
  for (Activation act : {Activation::kTanh, Activation::kSigmoid, Activation::kRelu}) {
    SCOPED_TRACE(activationName(act));
    Mlp net({3, 5, 4, 1}, act, 11);
    std::mt19937_64 rng(2);
    std::normal_distribution<double> n(0.0, 1.0);
    Eigen::MatrixXd x(3, 7);
    Eigen::RowVectorXd t(7), w(7);
    for (int c = 0; c < 7; ++c) {
      for (int r = 0; r < 3; ++r) x(r, c) = n(rng);
      t(c) = c % 3 == 0 ? 1.0 : c % 3 == 1 ? 0.0 : 0.5;
      w(c) = 0.5 + 0.25 * c;
    }
    for (auto& l : net.layers()) l.bias.setConstant(0.1);  // keep ReLU units off their kink
    const double decay = 1e-3;
    Mlp::Gradients g;
    net.lossAndGradient(x, t, w, decay, g);
    const double h = 1e-6;
    double worst = 0.0;
    for (size_t l = 0; l < net.layers().size(); ++l) {
      auto& W = net.layers()[l].weights;
      for (Eigen::Index i = 0; i < W.size(); ++i) {
        const double keep = W(i);
        Mlp::Gradients unused;
        W(i) = keep + h;
        const double up = net.lossAndGradient(x, t, w, decay, unused);
        W(i) = keep - h;
        const double down = net.lossAndGradient(x, t, w, decay, unused);
        W(i) = keep;
        worst = std::max(worst, std::abs((up - down) / (2 * h) - g.weights[l](i)));
      }
      auto& b = net.layers()[l].bias;
      for (Eigen::Index i = 0; i < b.size(); ++i) {
        const double keep = b(i);
        Mlp::Gradients unused;
        b(i) = keep + h;
        const double up = net.lossAndGradient(x, t, w, decay, unused);
        b(i) = keep - h;
        const double down = net.lossAndGradient(x, t, w, decay, unused);
        b(i) = keep;
        worst = std::max(worst, std::abs((up - down) / (2 * h) - g.bias[l](i)));
      }
    }
    EXPECT_LT(worst, 1e-6);
  }
}

TEST(Mlp, LearnsXor) {
  Eigen::MatrixXd x(2, 4);
  x << 0, 0, 1, 1, 0, 1, 0, 1;
  Eigen::RowVectorXd t(4), w = Eigen::RowVectorXd::Ones(4);
  t << 0, 1, 1, 0;
  Mlp net({2, 8, 8, 1}, Activation::kTanh, 5);
  AdamOptimizer adam(net, 0.02);
  Mlp::Gradients g;
  for (int i = 0; i < 2000; ++i) {
    net.lossAndGradient(x, t, w, 0.0, g);
    adam.step(net, g);
  }
  Eigen::RowVectorXd p(4);
  net.forward(x, p);
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(p(c), t(c), 0.1) << c;  // stated bar: within 0.1 of the target
}

TEST(Mlp, LearnsTwoSpirals) {
  // Two interleaved spirals, 2 x 100 points: a classic hard non-linear problem.
  const int n = 100;
  Eigen::MatrixXd x(2, 2 * n);
  Eigen::RowVectorXd t(2 * n), w = Eigen::RowVectorXd::Ones(2 * n);
  for (int i = 0; i < n; ++i) {
    const double r = 3.0 * (0.1 + 0.9 * i / n), a = 2.5 * M_PI * i / n;
    x.col(2 * i) << r * std::cos(a), r * std::sin(a);
    x.col(2 * i + 1) << -r * std::cos(a), -r * std::sin(a);
    t(2 * i) = 1;
    t(2 * i + 1) = 0;
  }
  Mlp net({2, 32, 32, 1}, Activation::kTanh, 3);
  AdamOptimizer adam(net, 0.01);
  Mlp::Gradients g;
  for (int i = 0; i < 4000; ++i) {
    net.lossAndGradient(x, t, w, 0.0, g);
    adam.step(net, g);
  }
  Eigen::RowVectorXd p(2 * n);
  net.forward(x, p);
  int right = 0;
  for (int c = 0; c < 2 * n; ++c) right += (p(c) > 0.5) == (t(c) == 1);
  EXPECT_GE(right, 0.97 * 2 * n);  // stated bar: 97% of the points
}

SensorNet smallModel(int sensors) {
  SensorNet m;
  m.net = Mlp({9, 4, 3, 1}, Activation::kTanh, 7);
  m.input_mean = Eigen::VectorXd::LinSpaced(9, 0.1, 0.9);
  m.input_scale = Eigen::VectorXd::Constant(9, 1.0 / 3.0);
  m.robot_name = "test";
  for (int i = 0; i < sensors; ++i) m.sensor_yaw_rad.push_back(i * 2 * M_PI / sensors);
  m.provenance = {{"seed", "7"}, {"note", "unit test"}};
  return m;
}

TEST(SensorNetFile, SaveLoadRoundTripIsExact) {
  const SensorNet m = smallModel(24);
  const std::string path = test::scratchDir("model") + "/m.yaml";
  saveSensorNet(path, m);
  const SensorNet back = loadSensorNet(path);
  ASSERT_EQ(back.net.sizes(), m.net.sizes());
  for (size_t l = 0; l < m.net.layers().size(); ++l) {
    EXPECT_TRUE(back.net.layers()[l].weights == m.net.layers()[l].weights);
    EXPECT_TRUE(back.net.layers()[l].bias == m.net.layers()[l].bias);
  }
  EXPECT_TRUE(back.input_mean == m.input_mean);
  EXPECT_TRUE(back.input_scale == m.input_scale);
  EXPECT_EQ(back.encoding, m.encoding);
  ASSERT_EQ(back.sensor_yaw_rad.size(), 24u);
  EXPECT_NEAR(back.sensor_yaw_rad[5], m.sensor_yaw_rad[5], 1e-12);
  EXPECT_EQ(back.provenance, m.provenance);
}

TEST(SensorNetFile, BadFilesAreRefusedNamingTheProblem) {
  const std::string dir = test::scratchDir("badmodel");
  saveSensorNet(dir + "/good.yaml", smallModel(24));
  const std::string good = readTextFile(dir + "/good.yaml");
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir + "/" + name) << text;
    return dir + "/" + name;
  };
  std::string nan_text = good;
  const auto bias = nan_text.find("bias: [") + 7;
  nan_text.replace(bias, nan_text.find(',', bias) - bias, ".nan");
  std::string sizes_text = good;
  const auto sizes = sizes_text.find("layer_sizes: [9, 4, 3, 1]");
  ASSERT_NE(sizes, std::string::npos);
  sizes_text.replace(sizes, 25, "layer_sizes: [9, 5, 3, 1]");
  const struct {
    std::string path;
    std::string fragment;
  } cases[] = {
      {write("truncated.yaml", good.substr(0, good.size() / 2)), "truncated.yaml"},
      {write("nan.yaml", nan_text), "NaN and Inf are not allowed"},
      {write("sizes.yaml", sizes_text), "expected 5 rows"},
      {write("empty.yaml", ""), "expected a YAML mapping"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.path);
    try {
      loadSensorNet(c.path);
      ADD_FAILURE() << "accepted a bad model file";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(c.fragment), std::string::npos) << e.what();
    }
  }
  // A model for another sonar layout is refused against the robot in use.
  const RobotConfig b21 = loadRobotConfig(std::string(SONAR_NN_SOURCE_DIR) + "/params/b21.yaml");
  try {
    smallModel(16).checkCompatible(b21, "m16.yaml");
    FAIL() << "accepted a 16-sonar model for a 24-sonar robot";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("trained for 16 sonars"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(smallModel(24).checkCompatible(b21, "m24.yaml"));
}

}  // namespace
}  // namespace sonar_nn
