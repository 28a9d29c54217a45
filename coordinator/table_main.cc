// spingrasp-table: a table's look-up entries to a file and back (storage/entry_file.h), so that a
// table built on a cluster can be shipped, committed and served elsewhere, and a check that a file's
// entries were computed for a given scenario.
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "coordinator/writer_lock.h"
#include "planner/model/scenario.h"
#include "runtime/atomic_file.h"
#include "runtime/cli_main.h"
#include "runtime/data_files.h"
#include "runtime/exit_codes.h"
#include "storage/database.h"
#include "storage/database_exit.h"
#include "storage/entry_file.h"

namespace spingrasp::coordinator {
namespace {

using runtime::kExitBadInput;
using runtime::kExitOk;

constexpr char kDescription[] =
    "spingrasp-table: look-up entries as files.\n"
    "  export  writes a table's entries (one feasible start per grid point, by --rule) with the hash of\n"
    "          the scenario they were computed for and the table's solver settings, as JSON (one entry\n"
    "          per line; docs/table-service.md, \"Entry files\"). The database is opened read-only.\n"
    "  import  makes a new, complete table of a file's entries in a database (created if missing),\n"
    "          which spingrasp-daemon serves like any other. The database must hold the file's scenario,\n"
    "          or --scenario gives it: a scenario whose hash differs from the file's is refused, naming\n"
    "          both. Takes the database's writer lock, as spingrasp-coordinator does.\n"
    "  failures writes a grid file (keys: one grid point per request) of the requests a learning\n"
    "          spingrasp-daemon (--learn) could not plan, for spingrasp-coordinator --grid.\n"
    "  check   exits 0 when a file's entries were computed for the scenario given, 1 when not (both\n"
    "          hashes printed).";

constexpr char kFooter[] =
    "Exit codes: 0 done (check: the scenario matches), 1 check: the scenario differs, failures: none noted,\n"
    "2 bad arguments, an\n"
    "unusable file or database, an unknown table, a scenario mismatch on import, the database's writer\n"
    "lock held; 3 internal error (docs/exit-codes.md).";

bool Exists(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0;
}

// The failed requests' keys (each once) as a grid file of keys, for spingrasp-coordinator --grid.
int WriteFailureGrid(const storage::EntryFile& file, const std::string& file_path, const std::string& out_path,
                     std::string name) {
  if (file.failed.empty()) {
    std::cerr << "spingrasp-table: " << file_path << " notes no failed request: no grid to write\n";
    return runtime::kExitNegative;
  }
  if (name.empty()) name = "failed-" + file.source.name;
  std::set<std::array<double, 4>> seen;
  std::ostringstream text;
  text.precision(17);
  text << "# The keys (at the paper-mode grasp time) of the requests spingrasp-daemon could not plan with table\n"
       << "# '" << file.source.name << "', from " << file_path << ": a grid for spingrasp-coordinator --grid.\n"
       << "format: spingrasp-grid 1\nname: " << nlohmann::json(name).dump() << "\nkeys:\n";
  for (const storage::FailedRequest& f : file.failed) {
    const std::array<double, 4> k = {f.key.phi1_deg, f.key.phi2_deg, f.key.phi3_deg, f.key.spin_deg_s};
    if (!seen.insert(k).second) continue;
    text << "  - [" << k[0] << ", " << k[1] << ", " << k[2] << ", " << k[3] << "]\n";
  }
  runtime::WriteFileAtomically(out_path, text.str());
  std::cout << "wrote " << seen.size() << " grid points (of " << file.failed.size() << " failed requests) to "
            << out_path << "\n";
  return kExitOk;
}

int Run(int argc, char** argv) {
  CLI::App app{kDescription};
  app.footer(kFooter);
  app.require_subcommand(1);
  std::string db_path, table, out_path, file_path, scenario_path, rule = "best-margin";

  CLI::App* exporter = app.add_subcommand("export", "write a table's look-up entries to a file");
  exporter->add_option("--db", db_path, "database file (read-only)")->required();
  exporter->add_option("--table", table, "table name")->required()->check(runtime::PlainText());
  exporter->add_option("--rule", rule, "which feasible start represents a grid point")
      ->capture_default_str()
      ->check(CLI::IsMember({"best-margin", "first-found"}));
  exporter->add_option("--out", out_path, "the entry file to write (replaced whole, never half-written)")->required();

  CLI::App* importer = app.add_subcommand("import", "make a table of a file's entries");
  importer->add_option("--db", db_path, "database file (created if missing)")->required();
  importer->add_option("--file", file_path, "the entry file")->required();
  importer->add_option("--table", table, "name of the new table (default: the file's source table name)")
      ->check(runtime::PlainText());
  importer->add_option("--scenario", scenario_path,
                       "scenario YAML to store first when the database does not hold the file's scenario");

  CLI::App* failures = app.add_subcommand("failures", "a grid file of the requests a learning daemon could not plan");
  std::string grid_name;
  failures->add_option("--file", file_path, "the daemon's learned file (<learn folder>/<table>.learned.json)")->required();
  failures->add_option("--out", out_path, "the grid file to write (keys: one grid point per failed request)")->required();
  failures->add_option("--name", grid_name, "the grid's name (default: failed-<source table>)");

  CLI::App* checker = app.add_subcommand("check", "does a file's scenario hash match a scenario?");
  checker->add_option("--file", file_path, "the entry file")->required();
  checker->add_option("--scenario", scenario_path, "scenario YAML")->required();

  if (const auto code = runtime::ParseCommandLine(app, argc, argv)) return *code;
  // The shipped entry files and the scenario are found from any folder (runtime/data_files.h).
  scenario_path = runtime::FindDataFile(scenario_path);
  if (importer->parsed() || checker->parsed()) file_path = runtime::FindDataFile(file_path);

  try {
    if (exporter->parsed()) {
      if (!Exists(db_path)) {
        std::cerr << "spingrasp-table: database '" << db_path << "' does not exist\n";
        return kExitBadInput;
      }
      storage::DatabaseOptions options;
      options.mode = storage::OpenMode::kReadOnly;
      storage::Database db(db_path, options);
      const storage::EntryFile file = storage::ExportEntries(db, table, storage::LookupRuleFromName(rule));
      storage::WriteEntryFile(file, out_path);
      std::cout << "exported " << file.entries.size() << " entries of table '" << table << "' (" << rule
                << ", scenario " << file.scenario_hash << ") to " << out_path << "\n";
      return kExitOk;
    }
    const storage::EntryFile file = storage::ReadEntryFile(file_path);
    if (failures->parsed()) return WriteFailureGrid(file, file_path, out_path, grid_name);
    std::optional<Scenario> scenario;
    if (!scenario_path.empty()) {
      scenario = LoadScenario(scenario_path);
      if (scenario->content_hash != file.scenario_hash) {
        std::cerr << "spingrasp-table: " << file_path << " holds entries for scenario " << file.scenario_hash << " ('"
                  << file.scenario_name << "'), but " << scenario_path << " is scenario " << scenario->content_hash
                  << " ('" << scenario->name << "')\n";
        return checker->parsed() ? runtime::kExitNegative : kExitBadInput;
      }
    }
    if (checker->parsed()) {
      std::cout << file_path << ": " << file.entries.size() << " entries for scenario " << file.scenario_hash
                << ", which is " << scenario_path << "\n";
      return kExitOk;
    }
    if (table.empty()) table = file.source.name;
    if (runtime::FirstControlCharacter(table)) {
      std::cerr << "spingrasp-table: " << file_path << ": source.name '" << runtime::Printable(table)
                << "' holds a control character; give --table\n";
      return kExitBadInput;
    }
    const WriterLock lock(db_path, table);
    storage::Database db(db_path);
    if (scenario && !db.GetScenario(scenario->content_hash)) {
      db.PutScenario(scenario->content_hash, scenario->name, scenario->content);
    }
    const storage::TableInfo info = storage::ImportEntries(db, file, table);
    std::cout << "imported " << file.entries.size() << " entries of '" << runtime::Printable(file.source.name)
              << "' as table '"
              << info.spec.name << "' (id " << info.table_id << ") in " << db_path << "\n";
    return kExitOk;
  } catch (const WriterLockError& e) {
    std::cerr << "spingrasp-table: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const ScenarioError& e) {
    std::cerr << "spingrasp-table: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "spingrasp-table: " << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace
}  // namespace spingrasp::coordinator

int main(int argc, char** argv) {
  return spingrasp::runtime::RunMain("spingrasp-table", [&] {
    return spingrasp::storage::WithDatabaseExitCodes("spingrasp-table",
                                                      [&] { return spingrasp::coordinator::Run(argc, argv); });
  });
}
