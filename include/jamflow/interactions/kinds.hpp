#pragma once
// Registry of the pair-interaction kinds: one line per kind, with how its forces scale with the
// shear rate (method 5.1 force components) and how its xF stresslet is split between the two
// particles (method 7). Meant for the pair loop of the forces/stress modules to iterate over.
#include <array>
#include <string_view>

namespace jamflow::interactions {

enum class InteractionKind { lubrication, contact_spring, contact_dashpot, repulsion, attraction };

/// Rate dependence of a force component (method 5.1): independent of or proportional to the rate.
enum class RateDependence { independent, proportional };

/// How a pair's xF stresslet is shared: by radius a_i/a_s (contacts) or one half each.
enum class StressSplitRule { by_radius, halves, none };

struct InteractionKindInfo {
  InteractionKind kind;
  std::string_view name;  ///< stress/force group name used in outputs
  RateDependence rate_dependence;
  StressSplitRule xf_split;
};

/// Lubrication has no xF part: its stress is the GU/ME stresslet of lubrication.hpp.
inline constexpr std::array<InteractionKindInfo, 5> kInteractionKinds{{
    {InteractionKind::lubrication, "hydro", RateDependence::proportional, StressSplitRule::none},
    {InteractionKind::contact_spring, "contact", RateDependence::independent, StressSplitRule::by_radius},
    {InteractionKind::contact_dashpot, "dashpot", RateDependence::proportional, StressSplitRule::by_radius},
    {InteractionKind::repulsion, "repulsion", RateDependence::independent, StressSplitRule::halves},
    {InteractionKind::attraction, "attraction", RateDependence::independent, StressSplitRule::halves},
}};

}  // namespace jamflow::interactions
