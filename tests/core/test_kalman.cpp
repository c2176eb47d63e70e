// Per-axis Kalman filter (paper eq. 5-17, SPEC §5): one step by hand, then a long sequence
// against cv::KalmanFilter (independent implementation) to 1e-9, for both noise models.
#include <cellguard/core/kalman.hpp>
#include <gtest/gtest.h>

#include <opencv2/video/tracking.hpp>
#include <random>

namespace {

using namespace cellguard::core;

TEST(Kalman, InitialisationIsThePapersEq10And11) {
  TrackerParams p;
  p.sigma0_m = 0.010;
  p.init_interval_s = 1.0 / 30.0;
  const AxisState s = axis_init(0.42, p);
  EXPECT_DOUBLE_EQ(s.x, 0.42);
  EXPECT_DOUBLE_EQ(s.v, 0.0);
  EXPECT_DOUBLE_EQ(s.p00, 1e-4);           // sigma^2
  EXPECT_DOUBLE_EQ(s.p01, 1e-4 * 30.0);    // sigma^2 / t
  EXPECT_DOUBLE_EQ(s.p11, 1e-4 * 900.0);   // sigma^2 / t^2
}

TEST(Kalman, ProcessNoiseModels) {
  TrackerParams p;
  p.noise_model = ProcessNoiseModel::kConstant;
  p.q_pos_m2 = 1e-5;
  p.q_vel_m2ps2 = 2e-5;
  ProcessNoise q = process_noise(p, 0.5);
  EXPECT_DOUBLE_EQ(q.q00, 1e-5);  // independent of dt (paper's Q0)
  EXPECT_DOUBLE_EQ(q.q01, 0.0);
  EXPECT_DOUBLE_EQ(q.q11, 2e-5);
  p.noise_model = ProcessNoiseModel::kWhiteAcceleration;
  p.sigma_accel_mps2 = 2.0;
  q = process_noise(p, 0.1);
  // sigma^2 [[dt^4/4, dt^3/2], [dt^3/2, dt^2]] = 4 * [[2.5e-5, 5e-4], [5e-4, 1e-2]]
  EXPECT_NEAR(q.q00, 1e-4, 1e-18);
  EXPECT_NEAR(q.q01, 2e-3, 1e-17);
  EXPECT_NEAR(q.q11, 4e-2, 1e-16);
}

TEST(Kalman, OneStepByHand) {
  TrackerParams p;
  p.sigma0_m = 0.01;
  p.init_interval_s = 0.1;
  p.noise_model = ProcessNoiseModel::kConstant;
  p.q_pos_m2 = 1e-4;
  p.q_vel_m2ps2 = 1e-3;
  const AxisState s0 = axis_init(1.0, p);  // P = [[1e-4, 1e-3], [1e-3, 1e-2]]
  const AxisState pr = axis_predict(s0, 0.1, p);
  // H P H^T: p00 = 1e-4 + 2*0.1*1e-3 + 0.01*1e-2 = 4e-4, + q = 5e-4
  //          p01 = 1e-3 + 0.1*1e-2 = 2e-3;  p11 = 1e-2 + 1e-3 = 1.1e-2
  EXPECT_NEAR(pr.x, 1.0, 1e-15);
  EXPECT_NEAR(pr.p00, 5e-4, 1e-15);
  EXPECT_NEAR(pr.p01, 2e-3, 1e-15);
  EXPECT_NEAR(pr.p11, 1.1e-2, 1e-15);
  const double r = 5e-4;
  const AxisState up = axis_update(pr, 1.02, r);
  // S = 1e-3; K = (0.5, 2); nu = 0.02 -> x = 1.01, v = 0.04
  // P = [[0.5*5e-4, 0.5*2e-3], [., 1.1e-2 - 2*2e-3]] = [[2.5e-4, 1e-3], [1e-3, 7e-3]]
  EXPECT_NEAR(up.x, 1.01, 1e-14);
  EXPECT_NEAR(up.v, 0.04, 1e-14);
  EXPECT_NEAR(up.p00, 2.5e-4, 1e-15);
  EXPECT_NEAR(up.p01, 1e-3, 1e-15);
  EXPECT_NEAR(up.p11, 7e-3, 1e-15);
}

void compare_with_opencv(ProcessNoiseModel model) {
  TrackerParams p;
  p.noise_model = model;
  p.sigma0_m = 0.010;
  p.init_interval_s = 1.0 / 30.0;
  p.q_pos_m2 = 1e-5;
  p.q_vel_m2ps2 = 1e-5;
  p.sigma_accel_mps2 = 3.0;
  const double r = 0.02 * 0.02;

  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.02);
  std::uniform_real_distribution<double> jitter(0.025, 0.045);  // irregular frame intervals

  cv::KalmanFilter kf(2, 1, 0, CV_64F);
  kf.measurementMatrix = (cv::Mat_<double>(1, 2) << 1, 0);
  kf.measurementNoiseCov = (cv::Mat_<double>(1, 1) << r);
  double truth = 0.3;
  AxisState ours = axis_init(truth + noise(rng), p);
  kf.statePost = (cv::Mat_<double>(2, 1) << ours.x, 0.0);
  kf.errorCovPost = (cv::Mat_<double>(2, 2) << ours.p00, ours.p01, ours.p01, ours.p11);
  for (int k = 0; k < 300; ++k) {
    const double dt = jitter(rng);
    truth += 0.6 * std::sin(0.05 * k) * dt;
    const double z = truth + noise(rng);
    const ProcessNoise q = process_noise(p, dt);
    kf.transitionMatrix = (cv::Mat_<double>(2, 2) << 1, dt, 0, 1);
    kf.processNoiseCov = (cv::Mat_<double>(2, 2) << q.q00, q.q01, q.q01, q.q11);
    kf.predict();
    kf.correct((cv::Mat_<double>(1, 1) << z));
    ours = axis_update(axis_predict(ours, dt, p), z, r);
    ASSERT_NEAR(ours.x, kf.statePost.at<double>(0), 1e-9) << k;
    ASSERT_NEAR(ours.v, kf.statePost.at<double>(1), 1e-9) << k;
    ASSERT_NEAR(ours.p00, kf.errorCovPost.at<double>(0, 0), 1e-9) << k;
    ASSERT_NEAR(ours.p01, kf.errorCovPost.at<double>(0, 1), 1e-9) << k;
    ASSERT_NEAR(ours.p01, kf.errorCovPost.at<double>(1, 0), 1e-9) << k;
    ASSERT_NEAR(ours.p11, kf.errorCovPost.at<double>(1, 1), 1e-9) << k;
  }
}

TEST(Kalman, MatchesOpenCvKalmanFilterWhiteAcceleration) { compare_with_opencv(ProcessNoiseModel::kWhiteAcceleration); }
TEST(Kalman, MatchesOpenCvKalmanFilterPaperConstantQ0) { compare_with_opencv(ProcessNoiseModel::kConstant); }

TEST(Kalman, FilteringReducesNoiseOnConstantVelocity) {
  // The paper's claim in miniature: the filtered estimate is closer to the truth than raw.
  TrackerParams p;
  p.sigma_accel_mps2 = 0.5;
  const double r = 0.02 * 0.02;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.02);
  AxisState s = axis_init(0.0, p);
  double raw_se = 0.0;
  double kf_se = 0.0;
  int n = 0;
  for (int k = 1; k <= 600; ++k) {
    const double truth = 0.4 * k / 30.0;
    const double z = truth + noise(rng);
    s = axis_update(axis_predict(s, 1.0 / 30.0, p), z, r);
    if (k > 60) {
      raw_se += (z - truth) * (z - truth);
      kf_se += (s.x - truth) * (s.x - truth);
      ++n;
    }
  }
  EXPECT_LT(std::sqrt(kf_se / n), 0.7 * std::sqrt(raw_se / n));
  EXPECT_NEAR(s.v, 0.4, 0.05);
}

}  // namespace
