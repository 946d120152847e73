// `graspcue mu0 --contacts FILE.json [--json]`: the grasp quality mu0 of 2 or 3 contacts
// (CONTRACT.md; physics/mu0.h). Input {"contacts": [{"position": [x,y,z], "normal": [nx,ny,nz]}]},
// normals pointing into the object. Output {"mu0": m | null, "contacts": n, "feasible": bool}.
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "app/command.h"
#include "app/lib/json_file.h"
#include "core/errors.h"
#include "physics/mu0.h"

namespace graspcue::app {
namespace {

struct Mu0Args {
  std::string path;
  bool json = false;
};

// Reads [x, y, z] from contacts[i].key; every problem names the file and the JSON location.
Eigen::Vector3d read_vector(const nlohmann::json& contact, const char* key, size_t i,
                            const std::string& where) {
  const std::string at = where + "contacts[" + std::to_string(i) + "]." + key;
  if (!contact.contains(key)) throw BadInput(at + " is missing");
  const nlohmann::json& v = contact[key];
  if (!v.is_array() || v.size() != 3) throw BadInput(at + " must be an array of 3 numbers");
  Eigen::Vector3d out;
  for (int k = 0; k < 3; ++k) {
    if (!v[k].is_number()) throw BadInput(at + " must be an array of 3 numbers");
    out[k] = v[k].get<double>();
    if (!std::isfinite(out[k])) throw BadInput(at + " has a non-finite number");
  }
  return out;
}

std::vector<physics::ContactPoint> read_contacts(const std::string& path) {
  const std::string where = "--contacts: " + path + ": ";
  const nlohmann::json doc = read_json_file(path, "--contacts");
  if (!doc.is_object()) throw BadInput(where + "expected a JSON object with \"contacts\"");
  if (!doc.contains("contacts")) throw BadInput(where + "\"contacts\" is missing");
  const nlohmann::json& list = doc["contacts"];
  if (!list.is_array()) throw BadInput(where + "\"contacts\" must be an array");
  if (list.size() != 2 && list.size() != 3) {
    throw BadInput(where + "needs 2 or 3 contacts (one per finger), got " +
                   std::to_string(list.size()));
  }
  std::vector<physics::ContactPoint> contacts;
  for (size_t i = 0; i < list.size(); ++i) {
    if (!list[i].is_object()) {
      throw BadInput(where + "contacts[" + std::to_string(i) +
                     "] must be an object with \"position\" and \"normal\"");
    }
    physics::ContactPoint c;
    c.position = read_vector(list[i], "position", i, where);
    c.normal = read_vector(list[i], "normal", i, where);
    if (!(c.normal.norm() > 0.0)) {
      throw BadInput(where + "contacts[" + std::to_string(i) + "].normal has zero length");
    }
    contacts.push_back(c);
  }
  return contacts;
}

void add_mu0(CLI::App& root) {
  auto* sub = root.add_subcommand(
      "mu0", "Minimum friction coefficient mu0 of 2 or 3 contacts pushing with equal force");
  auto args = std::make_shared<Mu0Args>();
  sub->add_option("--contacts", args->path,
                  "contacts JSON: {\"contacts\": [{\"position\": [x,y,z], \"normal\": "
                  "[nx,ny,nz]}, ...]}, normals pointing into the object")
      ->required();
  sub->add_flag("--json", args->json, "print one JSON object on stdout");
  sub->callback([args] {
    const std::vector<physics::ContactPoint> contacts = read_contacts(args->path);
    const physics::Mu0Result r = physics::compute_mu0(contacts);
    nlohmann::json out;
    out["mu0"] = r.feasible ? nlohmann::json(r.mu0) : nlohmann::json(nullptr);
    out["contacts"] = contacts.size();
    out["feasible"] = r.feasible;
    emit_result(out, args->json);
  });
}

}  // namespace
GRASPCUE_REGISTER_COMMAND(add_mu0);
}  // namespace graspcue::app
