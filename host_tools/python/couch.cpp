// SPDX-License-Identifier: Apache-2.0
// drr.couch_correction: the couch motion drr-register prints for a registered pose (common/
// couch_correction: IEC 61217 table-top translations, couch rotation, pitch and roll).
#include "binding.hpp"
#include "common/couch_correction.hpp"

namespace drr::python {

void bind_couch(py::module_ &m) {
    m.def(
        "_couch_correction",
        [](const py::object &found, const py::object &start, const std::string &dof, double patient_support_deg,
           const py::object &residual_from) {
            const drr_pose found_pose = pose_from(found), start_pose = pose_from(start);
            const tools::CouchDof couch = tools::couch_dof_from_name(dof);
            // With residual_from, as drr-register: the pitch and roll left are the free search's.
            const tools::CouchCorrection c =
                residual_from.is_none()
                    ? tools::couch_correction(found_pose, start_pose, couch, patient_support_deg)
                    : tools::couch_correction(found_pose, pose_from(residual_from), start_pose, couch, patient_support_deg);
            py::dict fields;
            fields["dof"] = tools::couch_dof_count(c.dof);
            fields["patient_support_deg"] = c.patient_support_deg;
            fields["lateral_mm"] = c.lateral_mm;
            fields["longitudinal_mm"] = c.longitudinal_mm;
            fields["vertical_mm"] = c.vertical_mm;
            fields["rotation_deg"] = c.rotation_deg;
            fields["pitch_deg"] = c.pitch_deg;
            fields["roll_deg"] = c.roll_deg;
            fields["residual_pitch_deg"] = c.residual_pitch_deg;
            fields["residual_roll_deg"] = c.residual_roll_deg;
            fields["summary"] = tools::couch_summary(c);
            return fields;
        },
        py::arg("found"), py::arg("start"), py::arg("dof"), py::arg("patient_support_deg"), py::arg("residual_from"),
        "drr.couch_correction's fields (see there).");
    m.def(
        "couch_search_space",
        [](const py::object &search, const py::object &start, const std::string &dof) {
            return search_to_python(
                tools::couch_search_space(search_from(search), pose_from(start), tools::couch_dof_from_name(dof)));
        },
        py::arg("search"), py::arg("start") = py::make_tuple(0, 0, 0, 0, 0, 0), py::arg("dof") = "6dof",
        "The search space for a couch of dof \"4dof\" or \"6dof\", as drr-register --couch makes it: `search` as it "
        "is for 6; for 4, rx and ry fixed at the start pose's (lo = hi), which a 4-DoF couch cannot correct, so "
        "that the registration finds what it can. ValueError when the start lies outside `search`.");
}

}  // namespace drr::python
