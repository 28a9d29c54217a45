// The scenario bundle: the exact bytes of a scenario's files in one text, so that a scenario can be hashed
// (Scenario::content_hash) and sent over DDS to workers, which rebuild the same Scenario from it.
//
// Format, version 1 (byte-exact, no escaping; sizes are byte counts in decimal):
//
//   spingrasp-scenario-bundle 1\n
//   file <name> <size>\n          one record per file; the first file is the scenario YAML, the others
//   <size bytes of the file>\n    are the files it names (v1: the URDF), under the name written in the YAML
//   ...
//   end\n
//
// Names are non-empty and contain no whitespace. Nothing may follow "end\n". The same files always give
// the same bundle, so the hash identifies the scenario's content, not where it was loaded from.
#pragma once

#include <string>
#include <vector>

namespace spingrasp {

struct BundleFile {
  std::string name;
  std::string text;
};

inline constexpr char kScenarioBundleMagic[] = "spingrasp-scenario-bundle 1";

/// Throws std::invalid_argument for an empty file list or a name that is empty or contains whitespace.
std::string MakeScenarioBundle(const std::vector<BundleFile>& files);

/// Splits a bundle into its files. Throws ScenarioError (file = `origin`, field = "bundle") when the text
/// is not a well-formed version-1 bundle.
std::vector<BundleFile> SplitScenarioBundle(const std::string& bundle, const std::string& origin);

}  // namespace spingrasp
