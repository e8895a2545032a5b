//! Serde for nalgebra vectors as plain arrays (checkpoints), without nalgebra's serde feature
//! (which would rebuild half the dependency tree with serde on its complex numbers).

use crate::Vec2;
use nalgebra::Vector3;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// `Vec<Vec2>` as `[[x, z], ...]`.
pub mod points {
    use super::*;

    pub fn serialize<S: Serializer>(v: &[Vec2], s: S) -> Result<S::Ok, S::Error> {
        let a: Vec<[f64; 2]> = v.iter().map(|p| [p.x, p.y]).collect();
        a.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Vec2>, D::Error> {
        let a: Vec<[f64; 2]> = Vec::deserialize(d)?;
        Ok(a.into_iter().map(|[x, z]| Vec2::new(x, z)).collect())
    }
}

/// `Vec2` as `[x, z]`.
pub mod point {
    use super::*;

    pub fn serialize<S: Serializer>(p: &Vec2, s: S) -> Result<S::Ok, S::Error> {
        [p.x, p.y].serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec2, D::Error> {
        let [x, z] = <[f64; 2]>::deserialize(d)?;
        Ok(Vec2::new(x, z))
    }
}

/// `Vector3` as `[a, b, c]`.
pub mod vector3 {
    use super::*;

    pub fn serialize<S: Serializer>(v: &Vector3<f64>, s: S) -> Result<S::Ok, S::Error> {
        [v[0], v[1], v[2]].serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vector3<f64>, D::Error> {
        let [a, b, c] = <[f64; 3]>::deserialize(d)?;
        Ok(Vector3::new(a, b, c))
    }
}

/// `Vec<Vec3>` as `[[x, y, z], ...]`.
pub mod points3 {
    use super::*;
    use crate::Vec3;

    pub fn serialize<S: Serializer>(v: &[Vec3], s: S) -> Result<S::Ok, S::Error> {
        let a: Vec<[f64; 3]> = v.iter().map(|p| [p.x, p.y, p.z]).collect();
        a.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Vec3>, D::Error> {
        let a: Vec<[f64; 3]> = Vec::deserialize(d)?;
        Ok(a.into_iter().map(|[x, y, z]| Vec3::new(x, y, z)).collect())
    }
}
