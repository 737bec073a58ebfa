//! An elevation grid as read from a file, before it becomes a spline: the heights, the node
//! spacing in metres, where the grid sits on the map, and its coordinate reference system.

/// The coordinate reference system of a terrain model.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Crs {
    /// Projected, in metres (used as is).
    Projected {
        /// The EPSG code, when the file gives one.
        epsg: Option<u16>,
        /// The file's description (GeoTIFF citation), if any.
        citation: Option<String>,
    },
    /// Geographic (degrees), converted to local metres about the grid's centre: the metres
    /// per degree of the WGS 84 ellipsoid at the centre's latitude φ0, east
    /// `π/180 · N(φ0) cos φ0` and north `π/180 · M(φ0)` (N, M the prime-vertical and
    /// meridional radii of curvature) — a local equirectangular projection, whose relative
    /// error grows like (extent / Earth radius)², 1e-6 for a 10 km grid.
    Geographic {
        /// The EPSG code, when the file gives one.
        epsg: Option<u16>,
        /// Longitude and latitude (degrees) of the grid's centre.
        centre: [f64; 2],
        /// Degrees per node, east and north, as in the file.
        degrees_per_node: [f64; 2],
    },
    /// No georeferencing in the file; the spacing came from the user.
    None,
}

impl Crs {
    /// What map coordinates are in, for messages.
    pub fn units(&self) -> &'static str {
        match self {
            Crs::Projected { .. } => "easting, northing in metres",
            Crs::Geographic { .. } => "longitude, latitude in degrees",
            Crs::None => "metres from the south-west node: the file has no georeferencing",
        }
    }
}

/// A rectangular elevation grid: `heights[j·nx + i]`, column `i` from the west, row `j` from
/// the south; NaN where the file has no data.
#[derive(Debug, Clone)]
pub struct Dem {
    /// The file it came from (for messages).
    pub source: String,
    /// Columns.
    pub nx: usize,
    /// Rows.
    pub ny: usize,
    /// Heights (m, before any vertical scale).
    pub heights: Vec<f64>,
    /// Node spacing east and north (m).
    pub spacing: [f64; 2],
    /// Map coordinates of the south-west node (the centre of the south-west pixel), in the
    /// CRS's units (metres, or degrees of longitude and latitude).
    pub origin: [f64; 2],
    /// The coordinate reference system.
    pub crs: Crs,
}

/// WGS 84: semi-major axis (m) and first eccentricity squared.
const WGS84_A: f64 = 6_378_137.0;
const WGS84_E2: f64 = 6.694_379_990_141_317e-3;

/// Metres per degree of longitude and of latitude at latitude `lat` (degrees) on WGS 84.
pub fn metres_per_degree(lat: f64) -> [f64; 2] {
    metres_per_degree_on(lat, WGS84_A, WGS84_E2)
}

/// Metres per degree of longitude and of latitude at latitude `lat` (degrees) on the
/// ellipsoid of semi-major axis `a` (m) and first eccentricity squared `e2` (0 for a sphere,
/// as Mars's and the Moon's geographic systems often are).
pub fn metres_per_degree_on(lat: f64, a: f64, e2: f64) -> [f64; 2] {
    let phi = lat.to_radians();
    let w = (1.0 - e2 * phi.sin().powi(2)).sqrt();
    let n = a / w;
    let m = a * (1.0 - e2) / (w * w * w);
    let per_rad = std::f64::consts::PI / 180.0;
    [per_rad * n * phi.cos(), per_rad * m]
}

impl Dem {
    /// Lowest and highest height (NaN-free).
    pub fn range(&self) -> Option<(f64, f64)> {
        self.heights
            .iter()
            .filter(|h| !h.is_nan())
            .fold(None, |acc, &h| match acc {
                None => Some((h, h)),
                Some((lo, hi)) => Some((lo.min(h), hi.max(h))),
            })
    }

    /// The part `[i0, i0 + nx) × [j0, j0 + ny)` (columns, rows from the south-west), cut out
    /// in place (no second grid: the window's rows move down to the front of the heights).
    pub fn crop(mut self, window: [usize; 4]) -> Result<Dem, String> {
        let [i0, j0, nx, ny] = window;
        let inside =
            |start: usize, len: usize, n: usize| start.checked_add(len).is_some_and(|e| e <= n);
        if nx == 0 || ny == 0 || !inside(i0, nx, self.nx) || !inside(j0, ny, self.ny) {
            return Err(format!(
                "the window [{i0}, {j0}, {nx}, {ny}] (first column, first row from the south, \
                 columns, rows) is not inside the {} × {} grid",
                self.nx, self.ny
            ));
        }
        for j in 0..ny {
            let from = (j0 + j) * self.nx + i0;
            // `from ≥ j·nx` (the window's rows start no earlier than their new places).
            self.heights.copy_within(from..from + nx, j * nx);
        }
        self.heights.truncate(nx * ny);
        self.heights.shrink_to_fit();
        let (ex, ey) = self.map_per_node();
        self.origin = [
            self.origin[0] + i0 as f64 * ex,
            self.origin[1] + j0 as f64 * ey,
        ];
        self.nx = nx;
        self.ny = ny;
        Ok(self)
    }

    /// Map units per node east and north (metres, or degrees for a geographic CRS).
    pub fn map_per_node(&self) -> (f64, f64) {
        match &self.crs {
            Crs::Geographic {
                degrees_per_node, ..
            } => (degrees_per_node[0], degrees_per_node[1]),
            _ => (self.spacing[0], self.spacing[1]),
        }
    }

    /// The first node with no data, as (column, row from the south).
    pub fn first_nodata(&self) -> Option<(usize, usize)> {
        self.heights
            .iter()
            .position(|h| h.is_nan())
            .map(|k| (k % self.nx, k / self.nx))
    }
}

impl Dem {
    /// The grid of `nx × ny` heights (rows from the south) placed as the file says, or, for a
    /// file without georeferencing, at the `spacing` the user gave (which also overrides the
    /// file's): what every reader ends with.
    pub fn placed(
        nx: usize,
        ny: usize,
        heights: Vec<f64>,
        placement: Option<Placement>,
        spacing: Option<[f64; 2]>,
    ) -> Result<Dem, String> {
        let (spacing_m, origin, crs) = match (placement, spacing) {
            (Some(g), given) => {
                let (spacing_m, crs) = g.metric(nx, ny)?;
                (given.unwrap_or(spacing_m), g.origin(ny), crs)
            }
            (None, Some(s)) => (s, [0.0, 0.0], Crs::None),
            (None, None) => return Err(NO_GEOREFERENCING.into()),
        };
        Ok(Dem {
            source: String::new(),
            nx,
            ny,
            heights,
            spacing: spacing_m,
            origin,
            crs,
        })
    }
}

/// What a file without georeferencing is told.
pub const NO_GEOREFERENCING: &str = "no georeferencing (no ModelPixelScale + ModelTiepoint or \
     ModelTransformation, nor a geotransform): give the node spacing in metres, \
     `[surface.terrain] spacing = [DX, DY]` in a scenario or `--spacing DX,DY` on the command \
     line";

/// Where a raster sits on the map, as its file says (GeoTIFF tags, or GDAL's geotransform and
/// spatial reference): the centre of its north-west pixel and the map units per pixel.
#[derive(Debug, Clone, PartialEq)]
pub struct Placement {
    /// Map coordinates of pixel (0, 0)'s centre.
    pub nw_centre: [f64; 2],
    /// Map units per pixel, east and north (both > 0).
    pub scale: [f64; 2],
    pub geographic: bool,
    pub epsg: Option<u16>,
    pub citation: Option<String>,
    /// The body's ellipsoid, semi-major and semi-minor axes (m), for a geographic grid off
    /// the Earth (Mars, the Moon); `None` is the Earth, whose datums all take WGS 84's
    /// ellipsoid here (they differ from it by less than 1e-5 relative in metres per degree).
    pub ellipsoid: Option<[f64; 2]>,
}

impl Placement {
    /// Map coordinates of the south-west pixel's centre.
    pub fn origin(&self, ny: usize) -> [f64; 2] {
        [
            self.nw_centre[0],
            self.nw_centre[1] - (ny as f64 - 1.0) * self.scale[1],
        ]
    }

    /// Node spacing in metres and the CRS.
    pub fn metric(&self, nx: usize, ny: usize) -> Result<([f64; 2], Crs), String> {
        if self.geographic {
            let centre = [
                self.nw_centre[0] + 0.5 * (nx as f64 - 1.0) * self.scale[0],
                self.nw_centre[1] - 0.5 * (ny as f64 - 1.0) * self.scale[1],
            ];
            if centre[1].is_nan() || centre[1].abs() >= 89.0 {
                return Err(format!(
                    "a geographic grid centred at latitude {}°: the local metric conversion \
                     needs |latitude| < 89°",
                    centre[1]
                ));
            }
            let [me, mn] = match self.ellipsoid {
                Some([a, b]) => metres_per_degree_on(centre[1], a, 1.0 - (b / a).powi(2)),
                None => metres_per_degree(centre[1]),
            };
            Ok((
                [self.scale[0] * me, self.scale[1] * mn],
                Crs::Geographic {
                    epsg: self.epsg,
                    centre,
                    degrees_per_node: self.scale,
                },
            ))
        } else {
            Ok((
                self.scale,
                Crs::Projected {
                    epsg: self.epsg,
                    citation: self.citation.clone(),
                },
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// At the equator a degree of longitude is a/1 · π/180; at 45° the textbook values
    /// (78 847 m and 111 132 m).
    #[test]
    fn metres_per_degree_on_wgs84() {
        let [e, _] = metres_per_degree(0.0);
        assert!((e - 111_319.49).abs() < 0.01);
        let [e, n] = metres_per_degree(45.0);
        assert!((e - 78_847.0).abs() < 1.0, "{e}");
        assert!((n - 111_132.0).abs() < 1.0, "{n}");
    }
}
