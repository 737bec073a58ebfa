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
    let phi = lat.to_radians();
    let w = (1.0 - WGS84_E2 * phi.sin().powi(2)).sqrt();
    let n = WGS84_A / w;
    let m = WGS84_A * (1.0 - WGS84_E2) / (w * w * w);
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

    /// The part `[i0, i0 + nx) × [j0, j0 + ny)` (columns, rows from the south-west).
    pub fn crop(&self, window: [usize; 4]) -> Result<Dem, String> {
        let [i0, j0, nx, ny] = window;
        if nx == 0 || ny == 0 || i0 + nx > self.nx || j0 + ny > self.ny {
            return Err(format!(
                "the window [{i0}, {j0}, {nx}, {ny}] (first column, first row from the south, \
                 columns, rows) is not inside the {} × {} grid",
                self.nx, self.ny
            ));
        }
        let mut heights = Vec::with_capacity(nx * ny);
        for j in j0..j0 + ny {
            heights.extend_from_slice(&self.heights[j * self.nx + i0..j * self.nx + i0 + nx]);
        }
        let (ex, ey) = self.map_per_node();
        Ok(Dem {
            source: self.source.clone(),
            nx,
            ny,
            heights,
            spacing: self.spacing,
            origin: [
                self.origin[0] + i0 as f64 * ex,
                self.origin[1] + j0 as f64 * ey,
            ],
            crs: self.crs.clone(),
        })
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
