#include "ident/model/rotations.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tests/test_support.h"

namespace ident {
namespace {

using testing::MatricesNear;

constexpr double kTolerance = 1e-12;  // a few dozen roundings of O(1) values
// Central differences with step h have error O(h^2) plus round-off
// eps/h: h = 1e-5 gives ~1e-10; compare at 1e-8.
constexpr double kStep = 1e-5;
constexpr double kFiniteDifferenceTolerance = 1e-8;

TEST(Rotations, ElementaryRotationsAreProperAndTurnTheRightWay) {
  const double a = 0.3;
  for (const Eigen::Matrix3d& R : {Rx(a), Ry(a), Rz(a)}) {
    EXPECT_TRUE(MatricesNear(
        R * R.transpose(), Eigen::Matrix3d::Identity(), kTolerance));
    EXPECT_NEAR(R.determinant(), 1.0, kTolerance);
  }
  // A positive angle turns x towards y about z, y towards z about x, z
  // towards x about y (right-hand rule).
  EXPECT_GT((Rz(a) * Eigen::Vector3d::UnitX()).y(), 0.0);
  EXPECT_GT((Rx(a) * Eigen::Vector3d::UnitY()).z(), 0.0);
  EXPECT_GT((Ry(a) * Eigen::Vector3d::UnitZ()).x(), 0.0);
  EXPECT_TRUE(MatricesNear(
      Rz(a), AxisAngleRotation(Eigen::Vector3d::UnitZ(), a), kTolerance));
}

// Elementary rotations written out here, independently of the library's.
Eigen::Matrix3d HandRx(double a) {
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return R;
}
Eigen::Matrix3d HandRy(double a) {
  Eigen::Matrix3d R;
  R << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return R;
}
Eigen::Matrix3d HandRz(double a) {
  Eigen::Matrix3d R;
  R << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return R;
}

// The conventions as products, and entries of the closed forms (Siciliano
// et al., eqs. 2.18 and 2.21): a swapped composition order fails here,
// where a round trip would not notice it.
TEST(Rotations, EulerAndRpyAreTheStatedProductsOfElementaryRotations) {
  const double phi = 0.7, theta = -1.1, psi = 2.3;
  EXPECT_TRUE(MatricesNear(Rx(phi), HandRx(phi), kTolerance));
  EXPECT_TRUE(MatricesNear(Ry(phi), HandRy(phi), kTolerance));
  EXPECT_TRUE(MatricesNear(Rz(phi), HandRz(phi), kTolerance));
  const Eigen::Matrix3d zyz = RotationFromZyz(Eigen::Vector3d(phi, theta, psi));
  EXPECT_TRUE(MatricesNear(zyz, HandRz(phi) * HandRy(theta) * HandRz(psi),
                           kTolerance));
  EXPECT_NEAR(zyz(2, 2), std::cos(theta), kTolerance);
  EXPECT_NEAR(zyz(0, 2), std::cos(phi) * std::sin(theta), kTolerance);
  EXPECT_NEAR(zyz(2, 0), -std::sin(theta) * std::cos(psi), kTolerance);
  EXPECT_NEAR(zyz(2, 1), std::sin(theta) * std::sin(psi), kTolerance);
  const double roll = 0.4, pitch = -0.9, yaw = 1.7;
  const Eigen::Matrix3d rpy = RotationFromRpy(Eigen::Vector3d(roll, pitch, yaw));
  EXPECT_TRUE(MatricesNear(rpy, HandRz(yaw) * HandRy(pitch) * HandRx(roll),
                           kTolerance));
  EXPECT_NEAR(rpy(2, 0), -std::sin(pitch), kTolerance);
  EXPECT_NEAR(rpy(2, 1), std::cos(pitch) * std::sin(roll), kTolerance);
  EXPECT_NEAR(rpy(1, 0), std::sin(yaw) * std::cos(pitch), kTolerance);
  EXPECT_NEAR(rpy(0, 2),
              std::cos(yaw) * std::sin(pitch) * std::cos(roll) +
                  std::sin(yaw) * std::sin(roll),
              kTolerance);
  // And the extraction returns these angles from the hand-made products.
  EXPECT_TRUE(MatricesNear(
      RpyFromRotation(HandRz(yaw) * HandRy(pitch) * HandRx(roll)).angles,
      Eigen::Vector3d(roll, pitch, yaw), 1e-12));
  EXPECT_TRUE(MatricesNear(
      ZyzFromRotation(HandRz(phi) * HandRy(-theta) * HandRz(psi)).angles,
      Eigen::Vector3d(phi, -theta, psi), 1e-12));
}

TEST(Rotations, HomogeneousInverseUndoesTheTransform) {
  const Eigen::Matrix4d T =
      Homogeneous(Rx(0.2) * Rz(-1.1), Eigen::Vector3d(0.3, -2.0, 0.5));
  EXPECT_TRUE(MatricesNear(
      T * InverseHomogeneous(T), Eigen::Matrix4d::Identity(), kTolerance));
}

TEST(Rotations, ZyzRoundTripOverRandomAngles) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI),
      tilt(0.01, M_PI - 0.01);
  for (int trial = 0; trial < 1000; ++trial) {
    const Eigen::Vector3d a(angle(rng), tilt(rng), angle(rng));
    const EulerAngles e = ZyzFromRotation(RotationFromZyz(a));
    ASSERT_FALSE(e.singular);
    ASSERT_TRUE(MatricesNear(e.angles, a, 1e-9)) << "trial " << trial;
  }
}

TEST(Rotations, RpyRoundTripOverRandomAngles) {
  std::mt19937 rng(43);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI),
      pitch(-M_PI / 2 + 0.01, M_PI / 2 - 0.01);
  for (int trial = 0; trial < 1000; ++trial) {
    const Eigen::Vector3d a(angle(rng), pitch(rng), angle(rng));
    const EulerAngles e = RpyFromRotation(RotationFromRpy(a));
    ASSERT_FALSE(e.singular);
    ASSERT_TRUE(MatricesNear(e.angles, a, 1e-9)) << "trial " << trial;
  }
}

TEST(Rotations, ZyzSingularCasesKeepTheRotation) {
  for (const double theta : {0.0, M_PI}) {
    const Eigen::Matrix3d R =
        RotationFromZyz(Eigen::Vector3d(0.7, theta, -0.2));
    const EulerAngles e = ZyzFromRotation(R);
    EXPECT_TRUE(e.singular);
    EXPECT_EQ(e.angles(0), 0.0);
    EXPECT_TRUE(MatricesNear(RotationFromZyz(e.angles), R, kTolerance));
  }
}

TEST(Rotations, RpySingularCasesKeepTheRotation) {
  for (const double pitch : {M_PI / 2, -M_PI / 2}) {
    const Eigen::Matrix3d R = RotationFromRpy(Eigen::Vector3d(0.4, pitch, 1.3));
    const EulerAngles e = RpyFromRotation(R);
    EXPECT_TRUE(e.singular);
    EXPECT_TRUE(MatricesNear(RotationFromRpy(e.angles), R, kTolerance));
  }
}

// omega = T(phi) phi_dot, checked against the angular velocity of the matrix
// itself, S(omega) = dR/dt R^T, by central differences.
void ExpectRateMatrixMatches(
    Eigen::Matrix3d (*rotation)(const Eigen::Vector3d&),
    Eigen::Matrix3d (*rate)(const Eigen::Vector3d&)) {
  std::mt19937 rng(44);
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Vector3d phi(u(rng), u(rng) + 1.5, u(rng));
    const Eigen::Vector3d phi_dot(u(rng), u(rng), u(rng));
    const Eigen::Matrix3d R_dot =
        (rotation(phi + kStep * phi_dot) - rotation(phi - kStep * phi_dot)) /
        (2 * kStep);
    const Eigen::Matrix3d W = R_dot * rotation(phi).transpose();
    const Eigen::Vector3d omega(W(2, 1), W(0, 2), W(1, 0));
    ASSERT_TRUE(
        MatricesNear(rate(phi) * phi_dot, omega, kFiniteDifferenceTolerance));
  }
}

TEST(Rotations, ZyzRateMatrixGivesTheAngularVelocity) {
  ExpectRateMatrixMatches(&RotationFromZyz, &ZyzRateMatrix);
}

TEST(Rotations, RpyRateMatrixGivesTheAngularVelocity) {
  ExpectRateMatrixMatches(&RotationFromRpy, &RpyRateMatrix);
}

TEST(Rotations, RateMatricesAreSingularWhereTheAnglesAre) {
  EXPECT_NEAR(ZyzRateMatrix(Eigen::Vector3d(0.3, 0.0, 0.2)).determinant(),
              0.0,
              kTolerance);
  EXPECT_NEAR(RpyRateMatrix(Eigen::Vector3d(0.3, M_PI / 2, 0.2)).determinant(),
              0.0,
              kTolerance);
  // det T = -sin(theta) for ZYZ, cos(pitch) for RPY.
  EXPECT_NEAR(ZyzRateMatrix(Eigen::Vector3d(0.3, 0.5, 0.2)).determinant(),
              -std::sin(0.5),
              kTolerance);
  EXPECT_NEAR(RpyRateMatrix(Eigen::Vector3d(0.3, 0.5, 0.2)).determinant(),
              std::cos(0.5),
              kTolerance);
}

}  // namespace
}  // namespace ident
