#pragma once
// The JSON form of a DWWIKP map's metadata (no layers: those go to .npz/.vti and come to Python
// as arrays) and of the IKPI normalization: one serialiser each, behind summary.json, map.json
// and to_json() in Python.
#include "freeswing/core/json_writer.hpp"
#include "freeswing/dwwikp/dwwikp.hpp"

namespace freeswing {

void write_json(JsonWriter& j, const IkpiNormalization& n);
void write_json(JsonWriter& j, const MapOptions& o);
void write_json(JsonWriter& j, const DwwikpMap& m);
// The map's fields without the enclosing braces, for callers that add their own beside them.
void write_json_fields(JsonWriter& j, const DwwikpMap& m);

const char* kappa_scale_name(KappaScale k);
KappaScale parse_kappa_scale(const std::string& s);  // "log" | "linear", else InputError

}  // namespace freeswing
