//! Wrap objects and muscle paths of an `.osim` file.
//!
//! Wrap objects (`WrapCylinder`, `WrapSphere`, `WrapEllipsoid` in a body's `WrapObjectSet`)
//! become named obstacles: `translation` and `xyz_body_rotation` (body-fixed x-y-z) give the
//! obstacle frame, `quadrant` its side, `active` whether it wraps (an inactive object and the
//! path wraps that name it are kept: OpenSim counts them). A `GeometryPath` becomes via points, or wrapped via points
//! when it has `PathWrap`s; a path wrap's `range` (1-based path points, -1 for all) becomes the
//! 0-based range of points.

use std::collections::HashSet;

use roxmltree::Node;

use super::document::name_of;
use super::frames::{pose, xyz_rpy};
use super::skeleton::BodyFrames;
use super::Context;
use crate::geometry::{ObstacleSpec, PathWrapSpec, PointSpec, ShapeSpec};
use crate::model::spec::PathSpec;
use crate::Result;

/// The wrap objects read, and the names of those left out (unsupported kinds).
pub(crate) struct Obstacles {
    pub(crate) specs: Vec<ObstacleSpec>,
    pub(crate) inactive: HashSet<String>,
}

/// Reads every body's wrap objects (and the ground's, in OpenSim 4).
pub(crate) fn read_wrap_objects(cx: &mut Context, model: Node, frames: &BodyFrames) -> Result<Obstacles> {
    let doc = cx.doc;
    let mut holders: Vec<Node> = Vec::new();
    if let Some(g) = doc.child(model, "Ground") {
        holders.push(g);
    }
    if let Some(set) = doc.child(model, "BodySet") {
        holders.extend(doc.objects(set).into_iter().filter(|b| b.has_tag_name("Body")));
    }
    let mut out = Obstacles {
        specs: Vec::new(),
        inactive: HashSet::new(),
    };
    for body in holders {
        let body_name = name_of(body).to_string();
        let Some(set) = doc.child(body, "WrapObjectSet") else {
            continue;
        };
        for w in doc.objects(set) {
            if w.has_tag_name("groups") {
                continue;
            }
            let name = name_of(w).to_string();
            let shape = match w.tag_name().name() {
                "WrapCylinder" => ShapeSpec::Cylinder {
                    radius: doc.number_or(w, "radius", 1.0)?,
                    length: Some(doc.number_or(w, "length", 1.0)?),
                },
                "WrapSphere" => ShapeSpec::Sphere {
                    radius: doc.number_or(w, "radius", 1.0)?,
                },
                "WrapEllipsoid" => ShapeSpec::Ellipsoid {
                    radii: doc.fixed_or::<3>(w, "dimensions", [1.0; 3])?,
                },
                _ => {
                    cx.unsupported(w, format!("a wrap object of body '{body_name}': skipping it leaves the paths that wrap over it straight"));
                    out.inactive.insert(name);
                    continue;
                }
            };
            // an inactive object is kept, inactive: OpenSim still counts its path wraps (a path
            // of several wraps refines its cylinder tangents)
            let active = doc.flag_or(w, "active", true)?;
            let frame = pose(
                doc.fixed_or::<3>(w, "translation", [0.0; 3])?,
                doc.fixed_or::<3>(w, "xyz_body_rotation", [0.0; 3])?,
            );
            let (xyz, rpy) = xyz_rpy(&frames.pose(&body_name, &frame));
            let quadrant = doc.text(w, "quadrant").unwrap_or("all");
            let side = if quadrant.eq_ignore_ascii_case("all") || quadrant.is_empty() {
                None
            } else {
                // validated here, so a bad quadrant is an error at its own line
                crate::geometry::wrap::WrapSide::parse(quadrant).map_err(|e| {
                    doc.error(
                        doc.child(w, "quadrant").unwrap_or(w),
                        format!("wrap object '{name}': {e}"),
                    )
                })?;
                Some(quadrant.to_string())
            };
            out.specs.push(ObstacleSpec {
                name,
                body: body_name.clone(),
                xyz,
                rpy,
                shape,
                side,
                active,
            });
        }
    }
    Ok(out)
}

/// The path of a muscle from its `GeometryPath`.
pub(crate) fn read_path(
    cx: &mut Context,
    muscle: Node,
    frames: &BodyFrames,
    obstacles: &Obstacles,
) -> Result<PathSpec> {
    let doc = cx.doc;
    let muscle_name = name_of(muscle).to_string();
    let path = doc.require(muscle, "GeometryPath")?;
    let point_set = doc.require(path, "PathPointSet")?;
    let mut points = Vec::new();
    for p in doc.objects(point_set) {
        if p.has_tag_name("groups") {
            continue;
        }
        if !p.has_tag_name("PathPoint") {
            cx.unsupported(
                p,
                format!("a path point of muscle '{muscle_name}': skipping it leaves the point out of the path"),
            );
            continue;
        }
        // OpenSim 3: <body>; OpenSim 4: <socket_parent_frame>/bodyset/x</socket_parent_frame>
        let body = doc
            .text(p, "body")
            .or_else(|| doc.text(p, "socket_parent_frame"))
            .map(|b| b.rsplit('/').next().unwrap_or(b).to_string())
            .ok_or_else(|| {
                doc.error(
                    p,
                    format!("path point '{}': expected <body> or <socket_parent_frame>", name_of(p)),
                )
            })?;
        let location = doc.fixed_or::<3>(p, "location", [0.0; 3])?;
        points.push(PointSpec {
            position: frames.point(&body, location),
            body,
        });
    }
    if points.len() < 2 {
        return Err(doc.error(
            point_set,
            format!(
                "muscle '{muscle_name}': a path needs at least 2 points, found {}",
                points.len()
            ),
        ));
    }
    let mut wraps = Vec::new();
    if let Some(set) = doc.child(path, "PathWrapSet") {
        for w in doc.objects(set) {
            if !w.has_tag_name("PathWrap") {
                continue;
            }
            let object = doc.text(w, "wrap_object").unwrap_or("").to_string();
            if obstacles.inactive.contains(&object) {
                continue;
            }
            if !obstacles.specs.iter().any(|o| o.name == object) {
                return Err(doc.error(
                    w,
                    format!("muscle '{muscle_name}': path wrap over '{object}', which is no body's wrap object"),
                ));
            }
            let [start, end] = doc.fixed_or::<2>(w, "range", [-1.0, -1.0])?;
            let n = points.len();
            let first = if start < 1.0 { 0 } else { start as usize - 1 };
            let last = if end < 1.0 {
                n - 1
            } else {
                (end as usize - 1).min(n - 1)
            };
            if first >= last {
                return Err(doc.error(
                    w,
                    format!(
                        "muscle '{muscle_name}': path wrap over '{object}' has range {start} {end}, which \
                         spans no segment of its {n} points"
                    ),
                ));
            }
            let method = doc.text(w, "method").unwrap_or("hybrid");
            if method != "hybrid" && method != "midpoint" && method != "axial" {
                return Err(doc.error(
                    w,
                    format!("path wrap method '{method}': expected hybrid, midpoint or axial"),
                ));
            }
            wraps.push(PathWrapSpec {
                obstacle: object,
                range: if first == 0 && last == n - 1 {
                    None
                } else {
                    Some((first, last))
                },
                method: (method != "hybrid").then(|| method.to_string()),
            });
        }
    }
    Ok(if wraps.is_empty() {
        PathSpec::ViaPoints { points }
    } else {
        // OpenSim's own wrap algorithms and PathWrap rules (geometry::GeometryPath)
        PathSpec::GeometryPath { points, wraps }
    })
}
