//! Plain-data records: the one source of a part's GPU data layout.

use std::fmt::Write;

/// The scalar type of a record member.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Scalar {
    /// `f32`.
    F32,
    /// `u32`.
    U32,
    /// `i32`.
    I32,
}

impl Scalar {
    /// The WGSL type.
    pub fn wgsl(self) -> &'static str {
        match self {
            Self::F32 => "f32",
            Self::U32 => "u32",
            Self::I32 => "i32",
        }
    }

    /// WGSL reading this scalar from the `u32` word `word`.
    fn read_word(self, word: &str) -> String {
        match self {
            Self::U32 => word.to_string(),
            other => format!("bitcast<{}>({word})", other.wgsl()),
        }
    }
}

mod sealed {
    pub trait Sealed {}
}

/// A type a record member may have: a 4-byte scalar or a fixed array of them.
pub trait WgslMember: bytemuck::Pod + sealed::Sealed {
    /// The scalar type.
    const SCALAR: Scalar;
    /// `Some(n)` for an array of `n` scalars.
    const LEN: Option<usize>;
}

/// Anything a part can write into its [`WgslData`]: a record, a scalar or an array of scalars.
pub trait WgslWords: bytemuck::Pod {}

macro_rules! scalars {
    ($($t:ty => $s:ident),*) => {$(
        impl sealed::Sealed for $t {}
        impl WgslMember for $t {
            const SCALAR: Scalar = Scalar::$s;
            const LEN: Option<usize> = None;
        }
        impl<const N: usize> sealed::Sealed for [$t; N] {}
        impl<const N: usize> WgslMember for [$t; N] {
            const SCALAR: Scalar = Scalar::$s;
            const LEN: Option<usize> = Some(N);
        }
        impl WgslWords for $t {}
        impl<const N: usize> WgslWords for [$t; N] {}
    )*};
}
scalars!(f32 => F32, u32 => U32, i32 => I32);

/// One member of a record: its name, type and byte offset in the Rust struct.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Member {
    /// The member's name, the same in Rust and WGSL.
    pub name: &'static str,
    /// Its scalar type.
    pub scalar: Scalar,
    /// `Some(n)` for an array of `n` scalars.
    pub len: Option<usize>,
    /// Byte offset in the Rust struct (`offset_of!`).
    pub offset: usize,
}

impl Member {
    /// The member `name` of type `T` at byte `offset` (used by [`crate::wgsl_record!`]).
    pub const fn of<T: WgslMember>(name: &'static str, offset: usize) -> Self {
        Self {
            name,
            scalar: T::SCALAR,
            len: T::LEN,
            offset,
        }
    }

    /// The WGSL type.
    pub fn wgsl_type(&self) -> String {
        match self.len {
            None => self.scalar.wgsl().to_string(),
            Some(n) => format!("array<{}, {n}>", self.scalar.wgsl()),
        }
    }

    /// WGSL reading the member of the record at word `at`.
    fn load(&self, at: &str) -> String {
        let word = |i: usize| self.scalar.read_word(&format!("data[{at} + {}u]", self.offset / 4 + i));
        match self.len {
            None => word(0),
            Some(n) => format!(
                "{}({})",
                self.wgsl_type(),
                (0..n).map(word).collect::<Vec<_>>().join(", ")
            ),
        }
    }
}

/// The layout of a record type, as [`crate::wgsl_record!`] derives it from the Rust struct.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct RecordLayout {
    /// The struct's name, the same in Rust and WGSL.
    pub name: &'static str,
    /// Size in bytes (`size_of`).
    pub size: usize,
    /// The members in declaration order.
    pub members: &'static [Member],
}

impl RecordLayout {
    /// Size in 32-bit words.
    pub fn words(&self) -> usize {
        self.size / 4
    }

    /// The WGSL struct declaration alone.
    pub fn wgsl_struct(&self) -> String {
        let mut s = format!("struct {} {{\n", self.name);
        for m in self.members {
            let _ = writeln!(s, "    {}: {},", m.name, m.wgsl_type());
        }
        s.push_str("}\n");
        s
    }

    /// The struct, `<Name>_WORDS` and `<Name>_load(at)`, reading from the kernel's `data`.
    pub fn wgsl(&self) -> String {
        let name = self.name;
        let members: Vec<String> = self.members.iter().map(|m| m.load("at")).collect();
        format!(
            "{}const {name}_WORDS: u32 = {}u;\nfn {name}_load(at: u32) -> {name} {{\n    return {name}({});\n}}\n",
            self.wgsl_struct(),
            self.words(),
            members.join(", ")
        )
    }
}

/// A plain-data record mirrored by a WGSL struct; implement it with [`crate::wgsl_record!`].
pub trait WgslRecord: WgslWords {
    /// The layout, from the Rust declaration.
    const LAYOUT: RecordLayout;
}

/// Declares a plain-data record of a part's GPU data (see [`crate::gpu`]): a `repr(C)`
/// struct of 4-byte scalars and arrays of them, `bytemuck::Pod`, with its [`WgslRecord`]
/// layout. Any other member type, or padding, fails to compile.
///
/// ```
/// mppi::wgsl_record! {
///     /// A disc obstacle as the kernel reads it.
///     pub struct Disc { centre: [f32; 2], radius: f32, id: u32 }
/// }
/// use mppi::gpu::WgslRecord;
/// assert_eq!(Disc::LAYOUT.words(), 4);
/// assert!(Disc::LAYOUT.wgsl().contains("fn Disc_load(at: u32) -> Disc"));
/// let mut data = mppi::gpu::WgslData::default();
/// data.push(Disc { centre: [1.0, 2.0], radius: 0.5, id: 7 });
/// assert_eq!(data.words(), [1.0f32.to_bits(), 2.0f32.to_bits(), 0.5f32.to_bits(), 7]);
/// ```
#[macro_export]
macro_rules! wgsl_record {
    ($(#[$meta:meta])* $vis:vis struct $name:ident {
        $($(#[$fmeta:meta])* $fvis:vis $field:ident : $ty:ty),* $(,)?
    }) => {
        $(#[$meta])*
        #[repr(C)]
        #[derive(Debug, Clone, Copy, PartialEq)]
        $vis struct $name { $($(#[$fmeta])* $fvis $field: $ty),* }

        const _: () = {
            const fn member<T: $crate::gpu::WgslMember>() {}
            $(member::<$ty>();)*
            assert!(
                ::core::mem::size_of::<$name>() == 0 $(+ ::core::mem::size_of::<$ty>())*,
                "a record has no padding"
            );
        };
        // SAFETY: `repr(C)`, every member is `Pod` (a `WgslMember`) and there is no padding
        // (both checked above), so every bit pattern, zero included, is a valid value.
        unsafe impl $crate::__bytemuck::Zeroable for $name {}
        // SAFETY: as above.
        unsafe impl $crate::__bytemuck::Pod for $name {}
        impl $crate::gpu::WgslWords for $name {}
        impl $crate::gpu::WgslRecord for $name {
            const LAYOUT: $crate::gpu::RecordLayout = $crate::gpu::RecordLayout {
                name: stringify!($name),
                size: ::core::mem::size_of::<$name>(),
                members: &[$($crate::gpu::Member::of::<$ty>(
                    stringify!($field),
                    ::core::mem::offset_of!($name, $field),
                )),*],
            };
        }
    };
}

/// The 32-bit words of the parts' data for one solve, written by
/// [`GpuForm::write_data`](crate::gpu::GpuForm::write_data)
/// as records and scalars.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct WgslData {
    words: Vec<u32>,
}

impl WgslData {
    /// Appends one record or scalar.
    pub fn push<T: WgslWords>(&mut self, item: T) {
        self.extend(&[item]);
    }

    /// Appends records or scalars in order (an array, e.g. after its header).
    pub fn extend<T: WgslWords>(&mut self, items: &[T]) {
        self.words.extend_from_slice(bytemuck::cast_slice(items));
    }

    /// The words written so far.
    pub fn words(&self) -> &[u32] {
        &self.words
    }

    /// Number of words.
    pub fn len(&self) -> usize {
        self.words.len()
    }

    /// True when nothing was written.
    pub fn is_empty(&self) -> bool {
        self.words.is_empty()
    }

    /// Empties the data, keeping its allocation (a backend, before each solve).
    pub fn clear(&mut self) {
        self.words.clear();
    }

    /// Overwrites word `index` (a backend's header of part bases); panics when out of range.
    pub fn set(&mut self, index: usize, word: u32) {
        self.words[index] = word;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    crate::wgsl_record! {
        struct Sample { a: f32, b: [u32; 2], c: i32 }
    }

    #[test]
    fn layout_follows_the_declaration() {
        let l = Sample::LAYOUT;
        assert_eq!((l.name, l.size, l.words()), ("Sample", 16, 4));
        let offsets: Vec<_> = l.members.iter().map(|m| (m.name, m.offset, m.wgsl_type())).collect();
        assert_eq!(
            offsets,
            [
                ("a", 0, "f32".to_string()),
                ("b", 4, "array<u32, 2>".to_string()),
                ("c", 12, "i32".to_string())
            ]
        );
    }

    #[test]
    fn loader_reads_each_word_once_in_order() {
        let wgsl = Sample::LAYOUT.wgsl();
        assert!(wgsl.contains("const Sample_WORDS: u32 = 4u;"), "{wgsl}");
        assert!(
            wgsl.contains(
                "return Sample(bitcast<f32>(data[at + 0u]), array<u32, 2>(data[at + 1u], data[at + 2u]), \
                 bitcast<i32>(data[at + 3u]));"
            ),
            "{wgsl}"
        );
    }

    #[test]
    fn data_keeps_the_bits() {
        let mut d = WgslData::default();
        d.push(Sample {
            a: -0.0,
            b: [1, u32::MAX],
            c: -2,
        });
        d.extend(&[f32::NAN, 1.5]);
        assert_eq!(
            d.words(),
            [
                (-0.0f32).to_bits(),
                1,
                u32::MAX,
                (-2i32) as u32,
                f32::NAN.to_bits(),
                1.5f32.to_bits()
            ]
        );
        d.set(0, 9);
        assert_eq!(d.words()[0], 9);
        d.clear();
        assert!(d.is_empty());
    }
}
