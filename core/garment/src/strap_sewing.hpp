#pragma once
// Straps sewn onto a garment's top edge (thesis 6.5, tubular-strap sewing, fig. 6.8 and 6.9): a
// strap is a strip over the shoulder, made of the body's sections in planes across it (x fixed,
// front to back over the shoulder), each cut at the top edge's height and set a clearance off the
// body. Where its ends meet the garment's top ring, boundary nodes are first interpolated on the
// ring -- the ring's crossings of the strap's two edges, front and back -- so that the strip
// starts exactly at its edges; then the ring between those nodes and the strip's first row are
// joined by correspondence triangulation. The ring's edges there stop being boundary: the
// garment's openings become a neckline and two armholes.

#include <cstdint>
#include <vector>

#include "part_weave.hpp"
#include "scanstation/garment/dress_form.hpp"

namespace scanstation::garment {

struct Strap {
  float xLow = 0, xHigh = 0;  // its edges in the front view
};

// `topRing`: the vertices of the garment's top ring at height `topY`, in order round it. Fails when
// a strap's planes find no shoulder above the top edge, or its edges do not cross the ring front
// and back.
Status sewStraps(WovenParts& garment, const std::vector<std::uint32_t>& topRing, float topY, const std::vector<Strap>& straps, const DressForm& form,
                 float clearanceMm);

}  // namespace scanstation::garment
