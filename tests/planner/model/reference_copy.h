// A test fixture that edits a copy of the reference scenario (YAML with yaml-cpp, URDF with TinyXML)
// in a temporary folder and loads it, so that loader tests follow the reference files as they change.
// Shared by the loader's error tests and its bound tests.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <tinyxml.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include "planner/model/scenario.h"

namespace spingrasp::testing {

inline std::string ReadAll(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

inline std::filesystem::path ReferenceDir() {
  const char* root = std::getenv("SPINGRASP_SOURCE_DIR");
  return std::filesystem::path(root ? root : ".") / "scenarios" / "reference";
}

/// The child <tag name="name"> of parent; throws if the reference URDF has none.
inline TiXmlElement* Named(TiXmlElement* parent, const char* tag, const std::string& name) {
  for (TiXmlElement* e = parent->FirstChildElement(tag); e; e = e->NextSiblingElement(tag))
    if (e->Attribute("name") && name == e->Attribute("name")) return e;
  throw std::logic_error(std::string("reference URDF has no <") + tag + " name='" + name + "'>");
}

inline TiXmlElement* Child(TiXmlElement* parent, const char* tag) {
  TiXmlElement* e = parent->FirstChildElement(tag);
  if (!e) throw std::logic_error(std::string("reference URDF: missing <") + tag + ">");
  return e;
}

class ReferenceCopyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() /
           ("spingrasp_" + std::string(info->test_suite_name()) + "_" + std::to_string(getpid()) + "_" + info->name());
    std::filesystem::create_directories(dir_);
    yaml_ = ReadAll(ReferenceDir() / "scenario.yaml");
    urdf_ = ReadAll(ReferenceDir() / "servicer.urdf");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  YAML::Node Yaml() const { return YAML::Load(yaml_); }
  void SetYaml(const YAML::Node& node) {
    YAML::Emitter out;
    out << node;
    yaml_ = out.c_str();
  }
  void EditYaml(const std::function<void(YAML::Node&)>& edit) {
    YAML::Node y = Yaml();
    edit(y);
    SetYaml(y);
  }
  void EditUrdf(const std::function<void(TiXmlElement* robot)>& edit) {
    TiXmlDocument doc;
    doc.Parse(urdf_.c_str());
    ASSERT_FALSE(doc.Error());
    edit(doc.RootElement());
    TiXmlPrinter printer;
    doc.Accept(&printer);
    urdf_ = printer.CStr();
  }

  /// Writes the copy; returns the path of its scenario.yaml.
  std::string Write() const {
    std::ofstream(dir_ / "scenario.yaml", std::ios::binary) << yaml_;
    std::ofstream(dir_ / "servicer.urdf", std::ios::binary) << urdf_;
    return (dir_ / "scenario.yaml").string();
  }

  /// Loads the copy; the error must name `file` (a file name) and `field`, plus any further words.
  void ExpectError(const std::string& file, const std::string& field, const std::vector<std::string>& words = {}) {
    const std::string path = Write();
    try {
      LoadScenario(path);
      ADD_FAILURE() << "loaded without error; expected an error on " << file << " / " << field;
    } catch (const ScenarioError& e) {
      const std::string what = e.what();
      EXPECT_NE(e.file().find(file), std::string::npos) << what;
      EXPECT_NE(what.find(file), std::string::npos) << what;
      EXPECT_NE(e.field().find(field), std::string::npos) << "field '" << e.field() << "' in: " << what;
      for (const std::string& w : words) EXPECT_NE(what.find(w), std::string::npos) << "'" << w << "' in: " << what;
    }
  }

  std::filesystem::path dir_;
  std::string yaml_, urdf_;
};

}  // namespace spingrasp::testing
