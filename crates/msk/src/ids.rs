//! Typed ids of model elements: indices into the flat arrays of [`Model`](crate::model::Model).
//!
//! Names are resolved to ids once, when a model is compiled; kernels only see ids.

macro_rules! define_id {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub struct $name(pub u32);

        impl $name {
            /// The index into the model array this id refers to.
            #[inline]
            pub fn index(self) -> usize {
                self.0 as usize
            }

            /// The id of the element at `index`.
            #[inline]
            pub fn from_index(index: usize) -> Self {
                Self(index as u32)
            }
        }
    };
}

define_id!(
    /// A body; `BodyId(0)` is always ground.
    BodyId
);
define_id!(
    /// A joint (mobilizer), in tree order: a joint's parent body is ground or the child of an earlier joint.
    JointId
);
define_id!(
    /// A generalised coordinate; its index is its slot in `q` and `u`.
    CoordinateId
);
define_id!(
    /// A wrap object (cylinder, ellipsoid, sphere) fixed to a body.
    WrapId
);
define_id!(
    /// A geometry path (of a muscle or a path actuator).
    PathId
);
define_id!(
    /// A muscle.
    MuscleId
);
define_id!(
    /// An actuator, in control order (the model's ForceSet order); its index is its slot in the controls vector.
    ActuatorId
);

impl BodyId {
    /// Ground, the inertial frame.
    pub const GROUND: BodyId = BodyId(0);
}
