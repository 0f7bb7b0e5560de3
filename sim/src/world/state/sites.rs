//! Build sites: what stands where, and where a building may go.

use super::*;

impl State {
    /// The metal spot whose centre is within snapping distance of `pos`.
    pub(super) fn spot_at(&self, pos: Pos) -> Option<usize> {
        self.map
            .metal_spots
            .iter()
            .enumerate()
            .filter(|(_, s)| s.pos.distance_2d(pos) <= SPOT_SNAP)
            .min_by(|a, b| {
                a.1.pos
                    .distance_2d(pos)
                    .total_cmp(&b.1.pos.distance_2d(pos))
            })
            .map(|(i, _)| i)
    }

    /// Where a building of type `def` near `pos` would stand (extractors snap to their spot), or why
    /// it cannot; `gap` is extra free space demanded around it.
    pub fn check_site(&self, def: UnitDefId, pos: Pos, gap: f32) -> Result<Pos, SiteProblem> {
        let ty = self.unit_type(def);
        let mut pos = pos;
        if ty.def.needs_geo {
            pos = self
                .map
                .geo_vents
                .iter()
                .copied()
                .filter(|v| v.distance_2d(pos) <= SPOT_SNAP)
                .min_by(|a, b| a.distance_2d(pos).total_cmp(&b.distance_2d(pos)))
                .ok_or(SiteProblem::NoGeoVent)?;
        }
        if ty.def.extracts_metal > 0.0 {
            let spot = self.spot_at(pos).ok_or(SiteProblem::NoFreeSpot)?;
            if let Some(owner) = self.spot_owner[spot] {
                return Err(SiteProblem::Occupied(owner));
            }
            pos = self.map.metal_spots[spot].pos;
        }
        let (hx, hz) = ty.half_extent();
        if !(pos.x.is_finite() && pos.z.is_finite())
            || pos.x - hx < 0.0
            || pos.z - hz < 0.0
            || pos.x + hx > self.map.width
            || pos.z + hz > self.map.height
        {
            return Err(SiteProblem::OutsideMap);
        }
        // The centre and the four corners must all suit the type (water or land).
        let corners = [(0.0, 0.0), (-hx, -hz), (hx, -hz), (-hx, hz), (hx, hz)];
        if !corners
            .iter()
            .all(|&(dx, dz)| self.map.suits(&ty.def, pos.x + dx, pos.z + dz))
        {
            return Err(SiteProblem::WrongDepth);
        }
        let mut blocker = None;
        // Buildings whose centres lie within this reach can overlap; the check below is exact.
        let reach = hx.max(hz) + gap + self.largest_half_extent;
        self.buildings.for_each_within(pos, reach * 1.5, |e, _| {
            if blocker.is_some() {
                return;
            }
            if let Some(other) = self.unit(e.id) {
                let (ox, oz) = self.unit_type(other.def).half_extent();
                if (other.pos.x - pos.x).abs() < hx + ox + gap
                    && (other.pos.z - pos.z).abs() < hz + oz + gap
                {
                    blocker = Some(e.id);
                }
            }
        });
        if let Some(b) = blocker {
            return Err(SiteProblem::Occupied(b));
        }
        Ok(pos)
    }

    /// Whether a building of type `def` at `pos` would come within two map squares of a
    /// factory: the engine's build-site search keeps clear of factories' open yards (the world
    /// counts every factory's yard as open).
    fn by_factory_yard(&self, def: UnitDefId, pos: Pos) -> bool {
        let Some(ty) = self.types.get(def) else {
            return false;
        };
        let (hx, hz) = ty.half_extent();
        let margin = 2.0 * SQUARE_SIZE;
        let mut near = false;
        let reach = hx.max(hz) + margin + self.largest_half_extent;
        self.buildings.for_each_within(pos, reach * 1.5, |e, _| {
            if near {
                return;
            }
            if let Some(other) = self.unit(e.id) {
                let other_ty = self.unit_type(other.def);
                if other_ty.is_factory() {
                    let (ox, oz) = other_ty.half_extent();
                    near = (other.pos.x - pos.x).abs() < hx + ox + margin
                        && (other.pos.z - pos.z).abs() < hz + oz + margin;
                }
            }
        });
        near
    }

    /// The engine's build-site search: the closest site to `near` within about `radius` where
    /// `def` fits; extractors: the closest free metal spot. Like the engine's, it may cover a metal
    /// spot with another building: keeping spots free is the AI's business.
    pub fn find_build_site(&self, def: UnitDefId, near: Pos, radius: f32) -> Option<Pos> {
        let ty = self.types.get(def)?;
        if !(near.x.is_finite() && near.z.is_finite() && radius.is_finite()) || radius < 0.0 {
            return None;
        }
        // Nothing lies farther than the map's diagonal.
        let radius = radius.min(self.map.width.hypot(self.map.height));
        if ty.def.needs_geo {
            let mut vents: Vec<Pos> = self
                .map
                .geo_vents
                .iter()
                .copied()
                .filter(|v| v.distance_2d(near) <= radius)
                .collect();
            vents.sort_by(|a, b| a.distance_2d(near).total_cmp(&b.distance_2d(near)));
            return vents
                .into_iter()
                .filter(|&v| !self.by_factory_yard(def, v))
                .find_map(|v| self.check_site(def, v, 0.0).ok());
        }
        if ty.def.extracts_metal > 0.0 {
            let mut spots: Vec<&crate::world::map::MetalSpot> = self
                .map
                .metal_spots
                .iter()
                .filter(|s| s.pos.distance_2d(near) <= radius)
                .collect();
            spots.sort_by(|a, b| a.pos.distance_2d(near).total_cmp(&b.pos.distance_2d(near)));
            return spots
                .into_iter()
                .filter(|s| !self.by_factory_yard(def, s.pos))
                .find_map(|s| self.check_site(def, s.pos, 0.0).ok());
        }
        // A water type where no water within reach is deep enough: no site (without trying them).
        if ty.def.min_water_depth > 0.0
            && !(ty.def.can_fly || ty.def.can_hover)
            && !self
                .map
                .any_depth_within(near, radius, ty.def.min_water_depth)
        {
            return None;
        }
        // The engine's search: offsets in build squares from `near`, nearest first, each snapped
        // to the build grid as the footprint's parity wants; the first site that fits and keeps
        // clear of factories' yards wins.
        let squares = ((radius / BUILD_SQUARE) as i32).clamp(1, MAX_SEARCH_SQUARES) as usize;
        let (sx, sz) = ty.def.footprint;
        let snap = |v: f32, size: i32| {
            if size & 2 != 0 {
                (v / BUILD_SQUARE).floor() * BUILD_SQUARE + SQUARE_SIZE
            } else {
                ((v + SQUARE_SIZE) / BUILD_SQUARE).floor() * BUILD_SQUARE
            }
        };
        search_offsets()
            .iter()
            .take((2 * squares).pow(2))
            .map(|&(dx, dz)| {
                Pos::new(
                    snap(near.x + dx as f32 * BUILD_SQUARE, sx),
                    near.y,
                    snap(near.z + dz as f32 * BUILD_SQUARE, sz),
                )
            })
            .find(|&p| self.check_site(def, p, 0.0).is_ok() && !self.by_factory_yard(def, p))
    }
}

/// A build square: two map squares, the grid buildings are placed on.
const BUILD_SQUARE: f32 = 2.0 * SQUARE_SIZE;
/// The engine searches at most this many build squares from the point asked about.
const MAX_SEARCH_SQUARES: i32 = 128;

/// The engine's table of search offsets (in build squares): a square of side twice the largest
/// search, in rows, sorted stably by distance. A search of `n` squares tries its first `(2n)²`.
fn search_offsets() -> &'static [(i32, i32)] {
    static OFFSETS: std::sync::OnceLock<Vec<(i32, i32)>> = std::sync::OnceLock::new();
    OFFSETS.get_or_init(|| {
        let r = MAX_SEARCH_SQUARES;
        let mut offsets: Vec<(i32, i32)> = (-r..r)
            .flat_map(|dz| (-r..r).map(move |dx| (dx, dz)))
            .collect();
        offsets.sort_by_key(|&(dx, dz)| dx * dx + dz * dz);
        offsets
    })
}
