//! [`F64s`] as a scalar of the algorithms ([`super::Scalar`]): the compound assignments and
//! nalgebra's `Zero`/`One`, per lane, so nalgebra's fixed-size vectors and matrices of lanes run
//! the scalar path's operations on every lane ([`super::Tree`]).

use crate::lanes::F64s;
use core::ops::{AddAssign, DivAssign, MulAssign, SubAssign};

macro_rules! assign {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const L: usize> $tr for F64s<L> {
            #[inline(always)]
            fn $f(&mut self, b: Self) {
                *self = *self $op b;
            }
        }
    };
}

assign!(AddAssign, add_assign, +);
assign!(SubAssign, sub_assign, -);
assign!(MulAssign, mul_assign, *);
assign!(DivAssign, div_assign, /);

impl<const L: usize> num_traits::Zero for F64s<L> {
    #[inline(always)]
    fn zero() -> Self {
        F64s([0.0; L])
    }
    /// Every lane zero (nalgebra asks it of constants: a `beta` of 0 or 1).
    #[inline(always)]
    fn is_zero(&self) -> bool {
        self.0.iter().all(|v| *v == 0.0)
    }
}

impl<const L: usize> num_traits::One for F64s<L> {
    #[inline(always)]
    fn one() -> Self {
        F64s([1.0; L])
    }
}
