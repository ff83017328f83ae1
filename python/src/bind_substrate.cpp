// Substrate: what the robot stands on (MODEL.md, "Substrates"), as static constructors with
// read-only parameters, equality and pickling; Robot and simulate take it.
#include <pybind11/stl.h>

#include <cmath>
#include <string>

#include "bindings.hpp"
#include "liftoff/error.hpp"

namespace liftoff::python {

namespace {

/// Python's float repr: the shortest string that round-trips.
std::string num(double x) { return py::repr(py::float_(x)).cast<std::string>(); }

SubstrateSpec make_spec(Substrate substrate, std::optional<double> e) {
  substrate.validate();
  if (e) {
    RobotParams probe;  // the robot's own check of e, so that the message is the same
    probe.e = *e;
    probe.validate();
  }
  return {substrate, e};
}

SubstrateSpec make_compliant(double m_s, double k_s, std::optional<double> zeta_s, std::optional<double> c_s,
                             std::optional<double> e) {
  CompliantPlatform p;
  p.m_s = m_s;
  p.k_s = k_s;
  // Neither damping parameter given means an undamped platform; both given is the core's error.
  p.zeta_s = zeta_s || c_s ? zeta_s : std::optional<double>(0.0);
  p.c_s = c_s;
  return make_spec(p, e);
}

SubstrateSpec make_granular(double k_g, double b_g, double m_f, double alpha, double m_add_max,
                            std::optional<double> e) {
  GranularBed b;
  b.k_g = k_g;
  b.b_g = b_g;
  b.m_f = m_f;
  b.alpha = alpha;
  b.m_add_max = m_add_max;
  return make_spec(b, e);
}

py::object optional(const std::optional<double>& x) { return x ? py::object(py::float_(*x)) : py::object(py::none()); }

/// The kind's parameters as given, in constructor order (a compliant platform's one damping parameter).
py::dict parameters(const Substrate& s) {
  py::dict d;
  if (const auto* p = s.compliant()) {
    d["m_s"] = p->m_s;
    d["k_s"] = p->k_s;
    if (p->c_s)
      d["c_s"] = *p->c_s;
    else
      d["zeta_s"] = p->zeta_s.value_or(0.0);
  } else if (const auto* b = s.granular()) {
    d["k_g"] = b->k_g;
    d["b_g"] = b->b_g;
    d["m_f"] = b->m_f;
    d["alpha"] = b->alpha;
    d["m_add_max"] = b->m_add_max;
  }
  return d;
}

/// kind, the parameters in constructor order (both damping slots for a platform), e: for
/// pickling, equality and hashing.
py::tuple state(const SubstrateSpec& spec) {
  const Substrate& s = spec.substrate;
  if (const auto* p = s.compliant())
    return py::make_tuple(s.name(), p->m_s, p->k_s, optional(p->zeta_s), optional(p->c_s), optional(spec.e));
  if (const auto* b = s.granular())
    return py::make_tuple(s.name(), b->k_g, b->b_g, b->m_f, b->alpha, b->m_add_max, optional(spec.e));
  return py::make_tuple(s.name(), optional(spec.e));
}

SubstrateSpec from_state(const py::tuple& t) {
  const auto kind = t.empty() ? std::string() : t[0].cast<std::string>();
  auto opt = [&t](std::size_t i) { return t[i].cast<std::optional<double>>(); };
  auto real = [&t](std::size_t i) { return t[i].cast<double>(); };
  if (kind == RigidGround::name && t.size() == 2) return make_spec(RigidGround{}, opt(1));
  if (kind == CompliantPlatform::name && t.size() == 6) return make_compliant(real(1), real(2), opt(3), opt(4), opt(5));
  if (kind == GranularBed::name && t.size() == 7)
    return make_granular(real(1), real(2), real(3), real(4), real(5), opt(6));
  throw py::value_error("Substrate: not a pickled Substrate state");
}

/// A read-only property of one kind's parameter; AttributeError on a substrate of another kind.
template <class Kind, class Get>
void kind_property(py::class_<SubstrateSpec>& cls, const char* name, Get get, const char* doc) {
  cls.def_property_readonly(
      name,
      [name, get](const SubstrateSpec& spec) -> py::object {
        const auto* kind = std::get_if<Kind>(&spec.substrate.parameters());
        if (!kind)
          throw py::attribute_error(std::string("Substrate.") + name + ": a " + spec.substrate.name() +
                                    " substrate has no " + name + " (only a " + Kind::name + " one)");
        return get(*kind);
      },
      doc);
}

}  // namespace

std::string substrate_repr(const SubstrateSpec& spec) {
  std::string out = std::string("Substrate.") + spec.substrate.name() + "(";
  std::string sep;
  for (const auto& [key, value] : parameters(spec.substrate)) {
    out += sep + key.cast<std::string>() + "=" + num(value.cast<double>());
    sep = ", ";
  }
  if (spec.e) out += sep + "e=" + num(*spec.e);
  return out + ")";
}

RobotParams with_substrate(RobotParams robot, const SubstrateSpec& spec) {
  robot.substrate = spec.substrate;
  if (spec.e) robot.e = *spec.e;
  robot.validate();
  return robot;
}

void bind_substrate(py::module_& m) {
  py::class_<SubstrateSpec> cls(m, "Substrate",
                                "What the robot stands on: rigid ground, a compliant platform or a granular bed.");
  cls.def_static("rigid", [](std::optional<double> e) { return make_spec(RigidGround{}, e); },
                 py::kw_only(), py::arg("e") = py::none(), "Rigid ground (the paper's).")
      .def_static("compliant", &make_compliant, py::arg("m_s"), py::arg("k_s"), py::kw_only(),
                  py::arg("zeta_s") = py::none(), py::arg("c_s") = py::none(), py::arg("e") = py::none(),
                  "A platform of mass m_s [kg] on a spring k_s [N/m], damped by zeta_s or c_s [N s/m].")
      .def_static("granular", &make_granular, py::kw_only(), py::arg("k_g") = 2000.0, py::arg("b_g") = 200.0,
                  py::arg("m_f") = 0.0, py::arg("alpha") = 2.0, py::arg("m_add_max") = 0.05,
                  py::arg("e") = py::none(), "A plastic granular bed (Katsuragi & Durian's force law).")
      .def_property_readonly("kind", [](const SubstrateSpec& s) { return s.substrate.name(); },
                             "'rigid', 'compliant' or 'granular'")
      .def_property_readonly("e", [](const SubstrateSpec& s) { return s.e; },
                             "the contact's restitution this substrate sets, or None (the robot's)")
      .def_property_readonly("parameters", [](const SubstrateSpec& s) { return parameters(s.substrate); },
                             "the kind's parameters as given, as a dict")
      .def("to_dict",
           [](const SubstrateSpec& s) {
             py::dict d;
             d["kind"] = s.substrate.name();
             d.attr("update")(parameters(s.substrate));
             d["e"] = optional(s.e);
             return d;
           },
           "kind, the parameters as given and e, as a JSON-ready dict")
      .def("__repr__", &substrate_repr)
      .def("__eq__",
           [](const SubstrateSpec& a, py::object b) {
             return py::isinstance<SubstrateSpec>(b) && state(a).equal(state(b.cast<const SubstrateSpec&>()));
           })
      .def("__hash__", [](const SubstrateSpec& s) { return py::hash(state(s)); })
      .def(py::pickle([](const SubstrateSpec& s) { return state(s); }, &from_state));
  kind_property<CompliantPlatform>(cls, "m_s", [](const CompliantPlatform& p) { return py::cast(p.m_s); },
                                   "platform mass [kg]");
  kind_property<CompliantPlatform>(cls, "k_s", [](const CompliantPlatform& p) { return py::cast(p.k_s); },
                                   "platform spring [N/m]");
  kind_property<CompliantPlatform>(
      cls, "zeta_s",
      [](const CompliantPlatform& p) { return py::cast(p.zeta_s ? *p.zeta_s : *p.c_s / (2.0 * std::sqrt(p.k_s * p.m_s))); },
      "platform damping ratio [-] (derived when c_s was given)");
  kind_property<CompliantPlatform>(cls, "c_s", [](const CompliantPlatform& p) { return py::cast(p.damping()); },
                                   "platform damping [N s/m] (derived when zeta_s was given)");
  kind_property<GranularBed>(cls, "k_g", [](const GranularBed& b) { return py::cast(b.k_g); }, "depth stiffness [N/m]");
  kind_property<GranularBed>(cls, "b_g", [](const GranularBed& b) { return py::cast(b.b_g); },
                             "inertial drag coefficient [kg/m]");
  kind_property<GranularBed>(cls, "m_f", [](const GranularBed& b) { return py::cast(b.m_f); }, "foot mass [kg]");
  kind_property<GranularBed>(cls, "alpha", [](const GranularBed& b) { return py::cast(b.alpha); },
                             "added grain mass per depth [kg/m]");
  kind_property<GranularBed>(cls, "m_add_max", [](const GranularBed& b) { return py::cast(b.m_add_max); },
                             "the most added mass [kg]");
}

}  // namespace liftoff::python
