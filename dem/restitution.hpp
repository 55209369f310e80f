#pragma once
// Mapping between the coefficient of restitution and the damping ratio of the Hertz-Mindlin law.
//
// The damping force -2 sqrt(5/6) beta sqrt(Sn m*) vn scales like delta^(1/4), so in units of the
// Hertz contact the equation of motion is X'' = -X^(3/2) - sqrt(5) |beta| X^(1/4) X' for every impact
// speed: restitution depends on beta alone. The textbook formula beta = ln e / sqrt(ln^2 e + pi^2)
// belongs to the linear spring-dashpot and misses the Hertz restitution by several per cent, so the
// default maps e to beta through the exact solution of that equation (computed once, tabulated).
namespace demcal::dem {

enum class RestitutionModel {
  kExactHertz,     // beta solves the damped Hertz impact exactly: rebound/approach = e
  kLinearFormula,  // beta = ln e / sqrt(ln^2 e + pi^2), as EDEM documents and LIGGGHTS implements
};

// Restitution produced by damping ratio |beta| (tensile normal force clipped to zero, as in the engine).
double hertz_restitution_for_damping(double beta_abs);
// |beta| that gives restitution e in (0, 1]; e = 1 gives 0.
double damping_for_restitution(double e, RestitutionModel model);
// The exact map, without the cache of damping_for_restitution.
double exact_damping_for_restitution(double e);

}  // namespace demcal::dem
