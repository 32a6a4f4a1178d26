//! The instruction set of the hot kernels, chosen when they run (pulp, the dispatcher of faer).
//!
//! The build targets baseline x86-64 (SSE2: two `f64` lanes). [`vectorized!`] compiles a
//! kernel a second time for AVX2 (x86-64-v3: four lanes) and runs that copy on a processor that
//! has it, detected once (`pulp::Arch`). The kernel's source is plain scalar Rust, vectorised by
//! the compiler in both copies; Rust never contracts `a * b + c` into a fused multiply-add, nor
//! reorders a sum, so both copies perform the same roundings in the same order and agree to the
//! bit (tested on every kernel, `linalg.rs`). Only the width of the vector instructions differs.
//! The kernels fuse their multiply-adds explicitly (`f64::mul_add`, correctly rounded on every
//! processor: one instruction in the AVX2 copy, the runtime's `fma` in the baseline one), which
//! keeps that agreement; code outside a dispatched body does not, since there each `mul_add`
//! would be a call. A closure is compiled apart, for the baseline: a dispatched body calls
//! `#[inline(always)]` functions only. No `unsafe` is written here: pulp holds it, behind its
//! runtime check.

/// Runs `$body`, with the named arguments, compiled for the best instruction set of the
/// processor (see the module's docs). Everything that `$body` calls must be
/// `#[inline(always)]` to be compiled into the vectorised copy; the types name the lifetime
/// `$lt`.
macro_rules! vectorized {
    ($lt:lifetime; $($arg:ident: $ty:ty),* => $out:ty, $body:expr) => {{
        struct Op<$lt> {
            $($arg: $ty,)*
            _borrow: ::core::marker::PhantomData<&$lt ()>,
        }
        impl<$lt> ::pulp::WithSimd for Op<$lt> {
            type Output = $out;
            #[inline(always)]
            fn with_simd<S: ::pulp::Simd>(self, _simd: S) -> $out {
                let Op { $($arg,)* .. } = self;
                $body
            }
        }
        ::pulp::Arch::new().dispatch(Op {
            $($arg,)*
            _borrow: ::core::marker::PhantomData,
        })
    }};
}

pub(crate) use vectorized;

/// Evaluates `$body` with `$n` bound to a constant when its value is one of the listed sizes
/// (the bundled models': 3, 4 or 7 degrees of freedom in a block), else to its value. An
/// `#[inline(always)]` body called in `$body` is then compiled once per constant, its loops
/// unrolled; the operations and their order are the body's, so every copy gives the same bits.
macro_rules! sized {
    ($n:ident in [$($k:literal),+] => $body:expr) => {
        match $n {
            $($k => {
                let $n: usize = $k;
                $body
            })+
            _ => $body,
        }
    };
}

pub(crate) use sized;
