// SPDX-License-Identifier: MIT
// The "faults" array of summary.json, strider-jitter's report and strider-fw's --out: one object per latched fault
// with its id, cycle, index and the value that tripped it.
#pragma once

#include <functional>
#include <string>

#include "control/core/fault.hpp"
#include "firmware/runtime/json_writer.hpp"

namespace strider::firmware {

/// Writes "faults": [...]; `target` (optional) adds a "target" field naming what the index refers to.
inline void FaultsJson(JsonWriter& j, const core::FaultSet& faults,
                       const std::function<std::string(const core::FaultRecord&)>& target = {}) {
  j.BeginArray("faults");
  for (int id = 1; id < static_cast<int>(core::FaultId::kCount); ++id) {
    const auto fid = static_cast<core::FaultId>(id);
    if (!faults.has(fid)) continue;
    const core::FaultRecord& r = faults.record(fid);
    j.BeginObject()
        .String("id", core::ToString(fid))
        .Integer("cycle", static_cast<long long>(r.cycle))
        .Integer("index", r.index);
    if (target) j.String("target", target(r));
    j.Number("value", r.value).EndObject();
  }
  j.EndArray();
}

}  // namespace strider::firmware
