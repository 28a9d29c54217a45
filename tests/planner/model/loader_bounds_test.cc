// The scenario loader's upper bounds (scenarios/reference/README.md, "Bounds"): a
// value that is finite and of the right sign but absurd (1e308 kg, 1e7 s of approach, 1e8 via points)
// stops the load with a ScenarioError naming the file and the field, instead of a hang or bad_alloc
// later. Each case edits a copy of the reference files, so the cases follow them as they change.
#include "planner/model/scenario.h"
#include "planner/model/scenario_bundle.h"
#include "tests/planner/model/reference_copy.h"

namespace spingrasp {
namespace {

using testing::Child;
using testing::Named;

class LoaderBounds : public testing::ReferenceCopyTest {};

// The bounds leave room: the reference, and values ten times its own, load.
TEST_F(LoaderBounds, TheReferenceAndGenerousValuesLoad) {
  EXPECT_NO_THROW(LoadScenario(Write()));
  EditYaml([](YAML::Node& y) {
    y["target"]["mass"] = 5350.0;
    y["phases"]["approach"] = 100.0;
    y["tolerances"]["via_points"] = 200;
  });
  EditUrdf([](TiXmlElement* robot) {
    Child(Child(Named(robot, "link", "arm_link_3"), "inertial"), "mass")->SetAttribute("value", "65");
  });
  EXPECT_NO_THROW(LoadScenario(Write()));
}

// --- URDF ---

TEST_F(LoaderBounds, UrdfLinkMassOf1e308) {
  EditUrdf([](TiXmlElement* robot) {
    Child(Child(Named(robot, "link", "arm_link_3"), "inertial"), "mass")->SetAttribute("value", "1e308");
  });
  ExpectError("servicer.urdf", "link 'arm_link_3' inertial mass", {"[0, 100000]", "1e+308"});
}

TEST_F(LoaderBounds, UrdfInertiaComponentHuge) {
  EditUrdf([](TiXmlElement* robot) {
    TiXmlElement* inertia = Child(Child(Named(robot, "link", "arm_link_2"), "inertial"), "inertia");
    inertia->SetAttribute("ixx", "1e300");
    inertia->SetAttribute("iyy", "1e300");
    inertia->SetAttribute("izz", "1e300");
  });
  ExpectError("servicer.urdf", "link 'arm_link_2' inertial inertia ixx", {"1e+300"});
}

TEST_F(LoaderBounds, UrdfJointOriginFarAway) {
  EditUrdf([](TiXmlElement* robot) {
    TiXmlElement* joint = robot->FirstChildElement("joint");
    Child(joint, "origin")->SetAttribute("xyz", "1e9 0 0");
  });
  ExpectError("servicer.urdf", "origin x", {"1e+09"});
}

TEST_F(LoaderBounds, UrdfJointVelocityLimitHuge) {
  EditUrdf([](TiXmlElement* robot) {
    for (TiXmlElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
      if (std::string(j->Attribute("type")) == "revolute") {
        Child(j, "limit")->SetAttribute("velocity", "1e12");
        return;
      }
    }
  });
  ExpectError("servicer.urdf", "limit velocity", {"[0, 100]"});
}

TEST_F(LoaderBounds, UrdfCollisionBoxHuge) {
  EditUrdf([](TiXmlElement* robot) {
    TiXmlElement* geometry = Child(Child(Named(robot, "link", "servicer_bus"), "collision"), "geometry");
    Child(geometry, "box")->SetAttribute("size", "1e6 1 1");
  });
  ExpectError("servicer.urdf", "box size", {"at most 20"});
}

TEST_F(LoaderBounds, UrdfTooManyElements) {
  EditUrdf([](TiXmlElement* robot) {
    for (int i = 0; i < 1100; ++i) {
      TiXmlElement link("link");
      link.SetAttribute("name", "extra_" + std::to_string(i));
      robot->InsertEndChild(link);
    }
  });
  ExpectError("servicer.urdf", "robot", {"more than the 1024 allowed"});
}

// --- YAML ---

TEST_F(LoaderBounds, ApproachOf1e7Seconds) {
  EditYaml([](YAML::Node& y) { y["phases"]["approach"] = 1e7; });
  ExpectError("scenario.yaml", "phases.approach", {"at most 1000"});
}

TEST_F(LoaderBounds, HundredMillionViaPoints) {
  EditYaml([](YAML::Node& y) { y["tolerances"]["via_points"] = 100000000; });
  ExpectError("scenario.yaml", "tolerances.via_points", {"2..1000", "100000000"});
}

TEST_F(LoaderBounds, TargetMassOf1e308) {
  EditYaml([](YAML::Node& y) { y["target"]["mass"] = 1e308; });
  ExpectError("scenario.yaml", "target.mass", {"at most 100000"});
}

TEST_F(LoaderBounds, TargetInertiaHuge) {
  EditYaml([](YAML::Node& y) { y["target"]["inertia"]["izz"] = 1e300; });
  ExpectError("scenario.yaml", "target.inertia.izz", {"[-1e+07, 1e+07]"});
}

TEST_F(LoaderBounds, TargetFarAway) {
  EditYaml([](YAML::Node& y) { y["target"]["com_distance"] = 1e9; });
  ExpectError("scenario.yaml", "target.com_distance", {"at most 100"});
}

TEST_F(LoaderBounds, GraspFrameFarAway) {
  EditYaml([](YAML::Node& y) { y["target"]["grasp_frame"]["xyz"][0] = 1e9; });
  ExpectError("scenario.yaml", "target.grasp_frame.xyz[0]", {"[-100, 100]"});
}

TEST_F(LoaderBounds, IntegratorToleranceBelowRoundOff) {
  EditYaml([](YAML::Node& y) { y["tolerances"]["integrator_tolerance"] = 1e-300; });
  ExpectError("scenario.yaml", "tolerances.integrator_tolerance", {"[1e-13, 0.01]"});
}

TEST_F(LoaderBounds, ServicerManeuverOfAYearChecked1000TimesASecond) {
  EditYaml([](YAML::Node& y) { y["servicer_maneuver"]["duration"] = 3.2e7; });
  ExpectError("scenario.yaml", "servicer_maneuver.duration", {"3600"});
  EditYaml([](YAML::Node& y) {
    y["servicer_maneuver"]["duration"] = 200.0;
    y["servicer_maneuver"]["check_rate_hz"] = 1000.0;
  });
  ExpectError("scenario.yaml", "servicer_maneuver.check_rate_hz", {"100"});
}

TEST_F(LoaderBounds, PairMarginHuge) {
  EditYaml([](YAML::Node& y) { y["collision_pairs"][1].push_back(50.0); });
  ExpectError("scenario.yaml", "collision_pairs[1][2]", {"at most 1"});
}

TEST_F(LoaderBounds, TooManyTargetBodies) {
  EditYaml([](YAML::Node& y) {
    for (int i = 0; i < 70; ++i) {
      YAML::Node body;
      body["name"] = "extra_" + std::to_string(i);
      body["box"] = std::vector<double>{0.1, 0.1, 0.1};
      body["xyz"] = std::vector<double>{0, 0, 0};
      y["target"]["collision"].push_back(body);
    }
  });
  ExpectError("scenario.yaml", "target.collision", {"at most 64"});
}

TEST_F(LoaderBounds, FileTooLarge) {
  yaml_ += "\n# " + std::string(17u << 20, 'x') + "\n";
  ExpectError("scenario.yaml", "file", {"bytes"});
}

TEST_F(LoaderBounds, BundleTooLarge) {
  EXPECT_THROW(ParseScenarioBundle(std::string(33u << 20, 'x'), "announcement"), ScenarioError);
}

}  // namespace
}  // namespace spingrasp
