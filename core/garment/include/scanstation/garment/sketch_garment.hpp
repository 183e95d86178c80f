#pragma once
// A garment built from its sketched outline (thesis 6.3.4 to 6.5). At levels every 20 mm on a grid
// fixed to the body (so that an edit moves only the levels it reaches), and at each edge and
// feature exactly, each segment the outline covers gets a ring:
// - the body's section there (the trunk's; below the crotch, the hull of both legs, which a skirt
//   goes round), its hollows spanned as taut as the tension says (6.4.3); below the level the
//   garment hangs from (the bust; a skirt's waistband) the hull of every level's section above,
//   down from there, since cloth falls from where it touches (the body only: an edit of the
//   outline does not move it);
// - a clearance out from the body, then grown out to the sketched sides: above the flare, as the
//   silhouette needs, most at the sides and least at the front and back (eq. 6-3, the garment
//   touching at its hanging points); below it, as a wavefront at constant speed (the skirt's or
//   coat's flare); then stretched so its front-view extent is the sketch's exactly.
// Sleeves are rings round the arms, grown out round to their sides, cut clear of the garment's
// body; the rings are woven into one surface (correspondence triangulation, with the sleeves and
// body sewn into the shoulders), open only at the neckline, hem and sleeve ends. A sleeveless
// garment's straps are sewn onto its top edge (strap_sewing). Nothing but
// those openings is held during smoothing: holding the ring it hangs from, as a library pattern
// does for its girth, leaves a crease round the garment there, and the grown rings keep their
// girths anyway.

#include <cstdint>
#include <vector>

#include "scanstation/garment/pattern.hpp"
#include "scanstation/garment/sketch_outline.hpp"

namespace scanstation::garment {

struct SketchGarment {
  Garment garment;                    // its `sketch` holds the outline
  std::vector<std::uint8_t> covered;  // per body vertex: under the garment
  float hem = 0, top = 0;             // the heights of its edges
  std::vector<float> sleeveEnds;      // and of each sleeve's end
  std::size_t straps = 0;             // sewn onto the top edge, which is then a neckline and two armholes, not level
};

Result<SketchGarment> makeSketchGarment(const DressForm& form, const SketchOutline& outline);

}  // namespace scanstation::garment
