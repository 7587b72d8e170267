//! Small constructors for Foxglove's well-known scene types, so the scene code reads as what it
//! draws rather than as nested `Option`s.

use foxglove::schemas::{
    line_primitive, Color, CubePrimitive, CylinderPrimitive, FrameTransform, LinePrimitive, Point3,
    Pose, Quaternion, SceneEntity, SpherePrimitive, Timestamp, Vector3,
};
use stoch_protocol::model::{self, Transform};

/// Foxglove's timestamp from ns since the Unix epoch.
pub fn timestamp(unix_ns: u64) -> Timestamp {
    let sec = u32::try_from(unix_ns / 1_000_000_000).unwrap_or(u32::MAX);
    Timestamp::new(sec, (unix_ns % 1_000_000_000) as u32)
}

pub fn vector(v: [f64; 3]) -> Vector3 {
    Vector3 {
        x: v[0],
        y: v[1],
        z: v[2],
    }
}

pub fn point(v: [f64; 3]) -> Point3 {
    Point3 {
        x: v[0],
        y: v[1],
        z: v[2],
    }
}

pub fn quaternion(q: model::Quaternion) -> Quaternion {
    Quaternion {
        x: q.x,
        y: q.y,
        z: q.z,
        w: q.w,
    }
}

/// A pose at `position_m` with no rotation.
pub fn at(position_m: [f64; 3]) -> Pose {
    Pose {
        position: Some(vector(position_m)),
        orientation: Some(quaternion(model::Quaternion::IDENTITY)),
    }
}

pub fn rgba(r: f64, g: f64, b: f64, a: f64) -> Color {
    Color { r, g, b, a }
}

/// `parent→child` at `unix_ns`.
pub fn frame_transform(
    unix_ns: u64,
    parent: &str,
    child: &str,
    transform: Transform,
) -> FrameTransform {
    FrameTransform {
        timestamp: Some(timestamp(unix_ns)),
        parent_frame_id: parent.to_string(),
        child_frame_id: child.to_string(),
        translation: Some(vector(transform.translation_m)),
        rotation: Some(quaternion(transform.rotation)),
    }
}

/// An entity in `frame` that follows the frame as it moves (`frame_locked`) and lives until it
/// is replaced by the next entity with the same id.
pub fn entity(unix_ns: u64, frame: &str, id: &str) -> SceneEntity {
    SceneEntity {
        timestamp: Some(timestamp(unix_ns)),
        frame_id: frame.to_string(),
        id: id.to_string(),
        frame_locked: true,
        ..SceneEntity::default()
    }
}

pub fn cube(centre_m: [f64; 3], size_m: [f64; 3], color: Color) -> CubePrimitive {
    CubePrimitive {
        pose: Some(at(centre_m)),
        size: Some(vector(size_m)),
        color: Some(color),
    }
}

/// A rod of `length_m` hanging from the frame's origin along −z: a link.
pub fn rod(length_m: f64, diameter_m: f64, color: Color) -> CylinderPrimitive {
    CylinderPrimitive {
        pose: Some(at([0.0, 0.0, -0.5 * length_m])),
        size: Some(vector([diameter_m, diameter_m, length_m])),
        bottom_scale: 1.0,
        top_scale: 1.0,
        color: Some(color),
    }
}

pub fn sphere(centre_m: [f64; 3], diameter_m: f64, color: Color) -> SpherePrimitive {
    SpherePrimitive {
        pose: Some(at(centre_m)),
        size: Some(vector([diameter_m; 3])),
        color: Some(color),
    }
}

/// A polyline through `points_m`, `thickness_px` wide on screen.
pub fn line_strip(points_m: &[[f64; 3]], thickness_px: f64, color: Color) -> LinePrimitive {
    LinePrimitive {
        r#type: line_primitive::Type::LineStrip as i32,
        pose: Some(at([0.0; 3])),
        thickness: thickness_px,
        scale_invariant: true,
        points: points_m.iter().map(|p| point(*p)).collect(),
        color: Some(color),
        ..LinePrimitive::default()
    }
}
