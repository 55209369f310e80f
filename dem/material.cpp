#include "dem/material.hpp"

#include <algorithm>

namespace demcal::dem {

void Material::complete_elastic_constants() {
  if (youngs_modulus <= 0.0 && shear_modulus > 0.0)
    youngs_modulus = 2.0 * shear_modulus * (1.0 + poisson_ratio);
  if (shear_modulus <= 0.0 && youngs_modulus > 0.0)
    shear_modulus = youngs_modulus / (2.0 * (1.0 + poisson_ratio));
  if (youngs_modulus <= 0.0 || shear_modulus <= 0.0)
    throw std::invalid_argument("material '" + name + "': needs youngs_modulus or shear_modulus > 0");
}

int MaterialTable::add(Material m) {
  m.complete_elastic_constants();
  for (const auto& existing : materials_)
    if (existing.name == m.name) throw std::invalid_argument("material '" + m.name + "' defined twice");
  materials_.push_back(std::move(m));
  return size() - 1;
}

int MaterialTable::index(const std::string& name) const {
  for (int i = 0; i < size(); ++i)
    if (materials_[i].name == name) return i;
  throw std::out_of_range("unknown material '" + name + "'");
}

void MaterialTable::set_pair(int a, int b, const PairProperties& p) {
  pairs_[{std::min(a, b), std::max(a, b)}] = p;
}

bool MaterialTable::has_pair(int a, int b) const {
  return pairs_.count({std::min(a, b), std::max(a, b)}) > 0;
}

const PairProperties& MaterialTable::pair(int a, int b) const {
  auto it = pairs_.find({std::min(a, b), std::max(a, b)});
  if (it == pairs_.end())
    throw std::out_of_range("no contact properties for material pair '" + materials_.at(a).name + "-" +
                            materials_.at(b).name + "'");
  return it->second;
}

}  // namespace demcal::dem
