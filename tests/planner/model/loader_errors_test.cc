// Bad scenario input stops the load with a ScenarioError naming the file and the field. Each case writes
// a broken copy of the reference scenario into a temporary folder (YAML edited with yaml-cpp, URDF with
// TinyXML, so the cases follow the reference files as they change).
#include "planner/model/scenario.h"
#include "planner/model/scenario_bundle.h"
#include "tests/planner/model/reference_copy.h"

namespace spingrasp {
namespace {

using testing::Child;
using testing::Named;

class LoaderErrors : public testing::ReferenceCopyTest {};

TEST_F(LoaderErrors, TheUnmodifiedCopyLoads) {
  EXPECT_NO_THROW(LoadScenario(Write()));
}

// --- URDF ---

TEST_F(LoaderErrors, MalformedUrdfXml) {
  const std::size_t end = urdf_.rfind("</robot>");
  ASSERT_NE(end, std::string::npos);
  urdf_.erase(end);
  urdf_ += "<link name=\"dangling\">\n";
  ExpectError("servicer.urdf", "XML", {"line"});
}

TEST_F(LoaderErrors, UrdfNegativeMass) {
  EditUrdf([](TiXmlElement* robot) {
    Child(Child(Named(robot, "link", "arm_link_3"), "inertial"), "mass")->SetAttribute("value", "-6.5");
  });
  ExpectError("servicer.urdf", "link 'arm_link_3' inertial mass", {"-6.5"});
}

TEST_F(LoaderErrors, UrdfMassNotANumber) {
  EditUrdf([](TiXmlElement* robot) {
    Child(Child(Named(robot, "link", "arm_link_3"), "inertial"), "mass")->SetAttribute("value", "heavy");
  });
  ExpectError("servicer.urdf", "robot", {"mass", "arm_link_3"});
}

TEST_F(LoaderErrors, UrdfNonPositiveDefiniteInertia) {
  EditUrdf([](TiXmlElement* robot) {
    Child(Child(Named(robot, "link", "arm_link_2"), "inertial"), "inertia")->SetAttribute("ixx", "-0.09");
  });
  ExpectError("servicer.urdf", "link 'arm_link_2' inertial inertia", {"positive definite"});
}

TEST_F(LoaderErrors, UrdfInertiaViolatingTriangleInequality) {
  EditUrdf([](TiXmlElement* robot) {
    Child(Child(Named(robot, "link", "arm_link_2"), "inertial"), "inertia")->SetAttribute("izz", "1.0");
  });
  ExpectError("servicer.urdf", "link 'arm_link_2' inertial inertia", {"triangle"});
}

TEST_F(LoaderErrors, UrdfPrismaticJointRejected) {
  EditUrdf([](TiXmlElement* robot) { Named(robot, "joint", "arm_joint_4")->SetAttribute("type", "prismatic"); });
  ExpectError("servicer.urdf", "joint 'arm_joint_4'", {"prismatic", "not supported"});
}

// Found by fuzz/urdf_fuzz: urdfdom leaks the links of a joint loop, so loops are rejected before it.
TEST_F(LoaderErrors, UrdfJointLoopRejected) {
  EditUrdf([](TiXmlElement* robot) {
    Child(Named(robot, "joint", "arm_joint_6"), "parent")->SetAttribute("link", "arm_link_6");
  });
  ExpectError("servicer.urdf", "joint 'arm_joint_6'", {"loop", "arm_link_6"});
}

TEST_F(LoaderErrors, UrdfCollisionWithoutName) {
  EditUrdf([](TiXmlElement* robot) { Child(Named(robot, "link", "arm_link_5"), "collision")->RemoveAttribute("name"); });
  ExpectError("servicer.urdf", "link 'arm_link_5' collision", {"name"});
}

TEST_F(LoaderErrors, UrdfDuplicateCollisionName) {
  EditUrdf([](TiXmlElement* robot) {
    Child(Named(robot, "link", "arm_link_5"), "collision")->SetAttribute("name", "arm_link_4");
  });
  ExpectError("servicer.urdf", "collision 'arm_link_4'", {"duplicate"});
}

TEST_F(LoaderErrors, UrdfMissingFile) {
  YAML::Node y = Yaml();
  y["urdf"] = "no_such_robot.urdf";
  SetYaml(y);
  ExpectError("scenario.yaml", "urdf", {"no_such_robot.urdf"});
}

// --- YAML ---

TEST_F(LoaderErrors, MalformedYaml) {
  yaml_ += "\ntarget: [unclosed\n";
  ExpectError("scenario.yaml", "YAML", {"line"});
}

TEST_F(LoaderErrors, MissingTargetMass) {
  YAML::Node y = Yaml();
  y["target"].remove("mass");
  SetYaml(y);
  ExpectError("scenario.yaml", "target.mass", {"missing"});
}

TEST_F(LoaderErrors, NegativeTargetMass) {
  YAML::Node y = Yaml();
  y["target"]["mass"] = -3;
  SetYaml(y);
  ExpectError("scenario.yaml", "target.mass", {"must be positive, got -3"});
}

TEST_F(LoaderErrors, TargetMassOfTheWrongType) {
  YAML::Node y = Yaml();
  y["target"]["mass"] = "heavy";
  SetYaml(y);
  ExpectError("scenario.yaml", "target.mass", {"number", "heavy"});
}

TEST_F(LoaderErrors, NonPositiveDefiniteTargetInertia) {
  YAML::Node y = Yaml();
  y["target"]["inertia"]["iyy"] = -5.0;
  SetYaml(y);
  ExpectError("scenario.yaml", "target.inertia", {"positive definite"});
}

TEST_F(LoaderErrors, TargetWithoutUniqueMajorAxis) {
  YAML::Node y = Yaml();
  y["target"]["inertia"]["ixx"] = y["target"]["inertia"]["izz"].as<double>();
  SetYaml(y);
  ExpectError("scenario.yaml", "target.inertia", {"unique"});
}

TEST_F(LoaderErrors, ThetaInWrongSize) {
  YAML::Node y = Yaml();
  YAML::Node theta = y["theta_in_deg"];
  YAML::Node shorter(YAML::NodeType::Sequence);
  for (std::size_t i = 0; i + 1 < theta.size(); ++i) shorter.push_back(theta[i]);
  y["theta_in_deg"] = shorter;
  SetYaml(y);
  ExpectError("scenario.yaml", "theta_in_deg", {"expected 7 values", "got 6"});
}

TEST_F(LoaderErrors, ThetaInOutsideTheJointLimits) {
  YAML::Node y = Yaml();
  y["theta_in_deg"][1] = -130.0;
  SetYaml(y);
  ExpectError("scenario.yaml", "theta_in_deg[1]", {"arm_joint_2", "joint limits"});
}

TEST_F(LoaderErrors, ThetaInOutsideTheApproachRange) {
  YAML::Node y = Yaml();
  y["theta_in_deg"][3] = 100.0;  // inside +-120, outside 75% of it
  SetYaml(y);
  ExpectError("scenario.yaml", "theta_in_deg[3]", {"arm_joint_4", "approach range"});
}

TEST_F(LoaderErrors, UnknownBodyInAPair) {
  YAML::Node y = Yaml();
  y["collision_pairs"][1][1] = "target_antenna";
  SetYaml(y);
  ExpectError("scenario.yaml", "collision_pairs[1]", {"unknown collision body 'target_antenna'"});
}

TEST_F(LoaderErrors, PairOnOneRigidBody) {
  YAML::Node y = Yaml();
  YAML::Node pair(YAML::NodeType::Sequence);
  pair.push_back("target_bus");
  pair.push_back("target_ring");
  y["collision_pairs"].push_back(pair);
  SetYaml(y);
  ExpectError("scenario.yaml", "collision_pairs[", {"same rigid body"});
}

TEST_F(LoaderErrors, PairListedTwice) {
  YAML::Node y = Yaml();
  YAML::Node pair(YAML::NodeType::Sequence);
  pair.push_back(y["collision_pairs"][1][1]);  // reversed order is the same pair
  pair.push_back(y["collision_pairs"][1][0]);
  y["collision_pairs"].push_back(pair);
  SetYaml(y);
  ExpectError("scenario.yaml", "collision_pairs[", {"listed twice"});
}

TEST_F(LoaderErrors, UnknownTopLevelKey) {
  YAML::Node y = Yaml();
  y["tolerences"] = YAML::Node(YAML::NodeType::Map);
  SetYaml(y);
  ExpectError("scenario.yaml", "tolerences", {"unknown key"});
}

TEST_F(LoaderErrors, UnknownNestedKey) {
  YAML::Node y = Yaml();
  y["gripper"]["dpre"] = 0.1;
  SetYaml(y);
  ExpectError("scenario.yaml", "gripper.dpre", {"unknown key"});
}

TEST_F(LoaderErrors, UnknownToolFrame) {
  YAML::Node y = Yaml();
  y["gripper"]["tool_frame"] = "flange";
  SetYaml(y);
  ExpectError("scenario.yaml", "gripper.tool_frame", {"'flange'", "servicer.urdf"});
}

TEST_F(LoaderErrors, DuplicateCollisionBodyNameAcrossFiles) {
  YAML::Node y = Yaml();
  y["target"]["collision"][0]["name"] = "gripper";
  SetYaml(y);
  ExpectError("scenario.yaml", "target.collision[0].name", {"duplicate", "servicer.urdf"});
}

TEST_F(LoaderErrors, GraspFrameWrongVectorSize) {
  YAML::Node y = Yaml();
  YAML::Node xy(YAML::NodeType::Sequence);
  xy.push_back(-0.6);
  xy.push_back(0.3);
  y["target"]["grasp_frame"]["xyz"] = xy;
  SetYaml(y);
  ExpectError("scenario.yaml", "target.grasp_frame.xyz", {"expected 3 values"});
}

TEST_F(LoaderErrors, NegativeMargin) {
  YAML::Node y = Yaml();
  y["collision_pairs"][1].push_back(-0.01);
  SetYaml(y);
  ExpectError("scenario.yaml", "collision_pairs[1][2]", {">= 0"});
}

// --- bundle ---

TEST_F(LoaderErrors, TruncatedBundle) {
  const Scenario s = LoadScenario(Write());
  try {
    ParseScenarioBundle(s.content.substr(0, s.content.size() / 2), "dds:task-7");
    ADD_FAILURE() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.file(), "dds:task-7");
    EXPECT_EQ(e.field(), "bundle");
  }
}

TEST_F(LoaderErrors, BundleWithBrokenYamlNamesOriginFileAndField) {
  YAML::Node y = Yaml();
  y["target"]["mass"] = -3;
  SetYaml(y);
  const std::string bundle = MakeScenarioBundle({{"scenario.yaml", yaml_}, {"servicer.urdf", urdf_}});
  try {
    ParseScenarioBundle(bundle, "dds:task-7");
    ADD_FAILURE() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.file(), "dds:task-7[scenario.yaml]");
    EXPECT_EQ(e.field(), "target.mass");
  }
}

TEST_F(LoaderErrors, BundleWithoutTheUrdf) {
  const std::string bundle = MakeScenarioBundle({{"scenario.yaml", yaml_}});
  try {
    ParseScenarioBundle(bundle, "dds:task-7");
    ADD_FAILURE() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.field(), "urdf");
    EXPECT_NE(std::string(e.what()).find("servicer.urdf"), std::string::npos) << e.what();
  }
}

TEST_F(LoaderErrors, BundleWithTrailingBytes) {
  const Scenario s = LoadScenario(Write());
  EXPECT_THROW(ParseScenarioBundle(s.content + "x", "dds:task-7"), ScenarioError);
}

}  // namespace
}  // namespace spingrasp
