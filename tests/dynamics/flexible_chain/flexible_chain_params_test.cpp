// The flexible chain's parameters: a rectangle's section, the derived per-length mass and bending
// stiffness, and validate()'s refusals, each naming the field with what it expected and got.
#include "dynamics/flexible_chain/flexible_chain_params.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>

#include "support/flexible_chain_arms.hpp"

namespace flexplan {
namespace {

using testing::modal;
using testing::seedArm;
using testing::unequalArm;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// validate()'s message for the seed arm changed by `change`; empty when it is accepted.
std::string refusal(const std::function<void(FlexibleChainParams&)>& change) {
  FlexibleChainParams p = seedArm();
  change(p);
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return {};
}

TEST(FlexibleLinkParams, RectangleSectionAndDerivedQuantities) {
  FlexibleLinkParams link;
  link.youngs_modulus = 7.1e10;
  link.density = 2700;
  link.setRectangle(0.004, 0.012);  // bends in the 4 mm direction
  EXPECT_NEAR(link.area, 4.8e-5, 1e-18);
  EXPECT_NEAR(link.second_moment, 0.012 * std::pow(0.004, 3) / 12.0, 1e-25);
  EXPECT_NEAR(link.second_moment, 6.4e-11, 1e-24);
  EXPECT_NEAR(link.massPerLength(), 0.1296, 1e-15);
  EXPECT_NEAR(link.bendingStiffness(), 4.544, 1e-12);
  // The same strip on edge is 9 times stiffer (I scales with the bending thickness cubed).
  FlexibleLinkParams edge = link;
  edge.setRectangle(0.012, 0.004);
  EXPECT_DOUBLE_EQ(edge.area, link.area);
  EXPECT_NEAR(edge.bendingStiffness() / link.bendingStiffness(), 9.0, 1e-12);
}

TEST(FlexibleChainParams, JointsCountTheLinks) {
  EXPECT_EQ(seedArm().joints(), 3);
  EXPECT_EQ(FlexibleChainParams{}.joints(), 0);
}

TEST(FlexibleChainParams, ValidArmsPass) {
  EXPECT_NO_THROW(seedArm().validate());
  EXPECT_NO_THROW(unequalArm().validate());
  EXPECT_NO_THROW(modal(seedArm(), 8).validate());  // 2 x 4 elements: every elastic coordinate
  EXPECT_EQ(refusal([](FlexibleChainParams& p) { p.links[0].elements = 200; }), "");
  EXPECT_EQ(refusal([](FlexibleChainParams& p) { p.links[2].shear_modulus = 0.0; }), "");
  EXPECT_EQ(refusal([](FlexibleChainParams& p) { p.damping_beta = 0.0; }), "");
}

TEST(FlexibleChainParams, CountsAreCheckedFirst) {
  EXPECT_EQ(refusal([](FlexibleChainParams& p) { p.links.clear(); }),
            "flexible chain: links must have at least 1 entry, got 0");
  EXPECT_EQ(refusal([](FlexibleChainParams& p) { p.hub_inertia.pop_back(); }),
            "flexible chain: joints must have one entry per link: expected 3, got 2");
}

TEST(FlexibleChainParams, LinkFieldsNameTheLinkTheBoundAndTheValue) {
  EXPECT_EQ(refusal([](FlexibleChainParams& p) { p.links[1].length = 0.0; }),
            "flexible chain: links[1].length must be a finite number > 0, got 0");
  EXPECT_EQ(refusal([](FlexibleChainParams& p) { p.links[0].youngs_modulus = -7e10; }),
            "flexible chain: links[0].youngs_modulus must be a finite number > 0, got -7e+10");
  EXPECT_EQ(refusal([](FlexibleChainParams& p) { p.links[2].density = kNaN; }),
            "flexible chain: links[2].density must be a finite number > 0, got nan");
  EXPECT_EQ(refusal([](FlexibleChainParams& p) { p.links[2].area = 0.0; }),
            "flexible chain: links[2].area must be a finite number > 0, got 0");
  EXPECT_EQ(refusal([](FlexibleChainParams& p) {
              p.links[1].second_moment = std::numeric_limits<double>::infinity();
            }),
            "flexible chain: links[1].second_moment must be a finite number > 0, got inf");
  EXPECT_EQ(refusal([](FlexibleChainParams& p) { p.links[0].shear_modulus = -1.0; }),
            "flexible chain: links[0].shear_modulus must be a finite number >= 0, got -1");
  EXPECT_EQ(refusal([](FlexibleChainParams& p) { p.links[1].tip_mass = -0.14; }),
            "flexible chain: links[1].tip_mass must be a finite number >= 0, got -0.14");
  EXPECT_EQ(refusal([](FlexibleChainParams& p) { p.links[2].tip_inertia = kNaN; }),
            "flexible chain: links[2].tip_inertia must be a finite number >= 0, got nan");
  EXPECT_EQ(refusal([](FlexibleChainParams& p) { p.links[0].elements = 0; }),
            "flexible chain: links[0].elements must be in [1, 200], got 0");
  EXPECT_EQ(refusal([](FlexibleChainParams& p) { p.links[2].elements = 201; }),
            "flexible chain: links[2].elements must be in [1, 200], got 201");
}

TEST(FlexibleChainParams, ChainFieldsNameTheirProblemFileKeys) {
  EXPECT_EQ(refusal([](FlexibleChainParams& p) { p.hub_inertia[1] = -1e-3; }),
            "flexible chain: joints[1].hub_inertia must be a finite number >= 0, got -0.001");
  EXPECT_EQ(refusal([](FlexibleChainParams& p) { p.payload_mass = -0.1; }),
            "flexible chain: payload.mass must be a finite number >= 0, got -0.1");
  EXPECT_EQ(refusal([](FlexibleChainParams& p) { p.payload_inertia = kNaN; }),
            "flexible chain: payload.inertia must be a finite number >= 0, got nan");
  EXPECT_EQ(refusal([](FlexibleChainParams& p) { p.damping_alpha = -2.0; }),
            "flexible chain: damping.alpha must be a finite number >= 0, got -2");
  EXPECT_EQ(refusal([](FlexibleChainParams& p) { p.damping_beta = -5e-4; }),
            "flexible chain: damping.beta must be a finite number >= 0, got -0.0005");
  EXPECT_EQ(refusal([](FlexibleChainParams& p) { p.gravity.y() = kNaN; }),
            "flexible chain: gravity must be finite");
}

TEST(FlexibleChainParams, ModesPerLinkAreBoundedByTheLinksElasticCoordinates) {
  FlexibleChainParams p = modal(seedArm(), 3);
  p.links[1].elements = 1;  // 2 elastic coordinates: 3 modes are too many
  try {
    p.validate();
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "flexible chain: modes_per_link must be in [1, 2] (2 x links[1].elements, the "
                 "link's elastic coordinates), got 3");
  }
  EXPECT_THROW(modal(seedArm(), 0).validate(), std::invalid_argument);
  // The finite-element model ignores modes_per_link.
  FlexibleChainParams fe = seedArm();
  fe.modes_per_link = 0;
  EXPECT_NO_THROW(fe.validate());
}

TEST(FlexibleChainParams, TheFirstBadFieldIsReported) {
  // Link 0 is checked before link 1, and a link's length before its density.
  EXPECT_EQ(refusal([](FlexibleChainParams& p) {
              p.links[1].length = -1.0;
              p.links[0].density = 0.0;
              p.links[0].length = 0.0;
            }),
            "flexible chain: links[0].length must be a finite number > 0, got 0");
}

}  // namespace
}  // namespace flexplan
