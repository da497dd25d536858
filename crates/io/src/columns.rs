//! The one table of `trajectory.csv` columns: name, unit, description and how to read the value
//! from a runner [`Row`]. Everything that writes or reads a column goes through [`Col`].

use aeroarm_core::family::{Family, Planar};
use aeroarm_sim::runner::Row;

/// One output column of rows `R` (the planar runner's [`Row`] unless said otherwise; the 3-D
/// table is [`crate::columns3::COLUMNS3`] over `Row3`).
pub struct Column<R: 'static = Row> {
    /// Header name in `trajectory.csv` (the scenario contract's names are binding).
    pub name: &'static str,
    /// Unit (`""` for flags).
    pub unit: &'static str,
    /// What it is.
    pub description: &'static str,
    /// The value in a row.
    pub get: fn(&R) -> f64,
}

impl<R> Clone for Column<R> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<R> Copy for Column<R> {}

/// A kind of row with its one column table: what [`crate::RowWriter`] and
/// [`crate::CsvRecorder`] write (planar [`Row`]: [`COLUMNS`]; 3-D `Row3`:
/// [`crate::columns3::COLUMNS3`]).
pub trait Tabled: Sized + 'static {
    /// The columns, in file order.
    const COLUMNS: &'static [Column<Self>];
}

/// The columns one run writes, in file order, each with its header name: its row's whole table
/// ([`Table::all`], what the planar and 3-D families write) or a selection of it renamed at run
/// time (the multirotor's, whose `q_<joint>` columns are named from the loaded URDF and whose
/// `thrust_<i>` columns are as many as the scenario's rotors). What [`crate::RowWriter`] and
/// [`crate::CsvRecorder`] write.
pub struct Table<R: 'static> {
    names: Vec<std::borrow::Cow<'static, str>>,
    columns: Vec<Column<R>>,
}

impl<R> Clone for Table<R> {
    fn clone(&self) -> Self {
        Self { names: self.names.clone(), columns: self.columns.clone() }
    }
}

impl<R> core::fmt::Debug for Table<R> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Table").field("names", &self.names).finish()
    }
}

impl<R: Tabled> Table<R> {
    /// Every column of `R`'s table under its own name.
    pub fn all() -> Self {
        R::COLUMNS.iter().map(|c| (std::borrow::Cow::Borrowed(c.name), *c)).collect()
    }
}

impl<R> FromIterator<(std::borrow::Cow<'static, str>, Column<R>)> for Table<R> {
    fn from_iter<I: IntoIterator<Item = (std::borrow::Cow<'static, str>, Column<R>)>>(it: I) -> Self {
        let (names, columns) = it.into_iter().unzip();
        Self { names, columns }
    }
}

impl<R> Table<R> {
    /// The header names, in file order.
    pub fn names(&self) -> impl ExactSizeIterator<Item = &str> {
        self.names.iter().map(|n| n.as_ref())
    }
    /// The columns (their own `name` is the table's, not necessarily the header's), in file order.
    pub fn columns(&self) -> &[Column<R>] {
        &self.columns
    }
    /// Number of columns.
    pub fn len(&self) -> usize {
        self.columns.len()
    }
    /// Whether there is none.
    pub fn is_empty(&self) -> bool {
        self.columns.is_empty()
    }
    /// The column written under header `name`.
    pub fn named(&self, name: &str) -> Option<&Column<R>> {
        self.names.iter().position(|n| n == name).map(|i| &self.columns[i])
    }
    /// A row's numbers, in file order.
    pub fn values(&self, row: &R) -> Vec<f64> {
        self.columns.iter().map(|c| (c.get)(row)).collect()
    }
}

impl<R> core::fmt::Debug for Column<R> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Column").field("name", &self.name).field("unit", &self.unit).finish()
    }
}

/// The one way a family declares its `trajectory.csv` table: `columns! { Col, COLUMNS, Row; ... }`
/// makes the handle enum `Col` (one variant per column, `col as usize` its index), the table
/// `COLUMNS: [Column<Row>; Col::COUNT]` in file order, the handle's lookups (`info`, `name`,
/// `unit`, `get`, `from_name`, `repeat`, `COUNT`, `ALL`) and `Row`'s [`Tabled`] impl. Each entry
/// is `Variant name unit description |row| value;`, `name` any constant `&str` expression, so that
/// the state and input columns take their names from the family's one list
/// ([`aeroarm_core::family::Family::STATE_NAMES`], `INPUT_NAMES`).
///
/// A column repeated per joint or rotor (the multirotor's `q_<joint>`, `thrust_<i>`) is one entry
/// `First [j in Second Third ...] (name) unit description |row| value;`: one variant and one table
/// entry per name in the brackets, `j` (0, 1, ...) bound in `name` and `value`. The table holds
/// the family's capacity; which of them a run writes, under which names (the URDF's joint names),
/// the family says at run time with a [`Table`] ([`Col::repeat`] tells the copies apart).
macro_rules! columns {
    ($col:ident, $table:ident, $row:ty; $( $var:ident $([$j:ident in $($more:ident)*])? ($name:expr) $unit:literal $desc:literal |$r:ident| $get:expr; )*) => {
        #[doc = concat!("A column of `trajectory.csv` of a [`", stringify!($row), "`], in file order: the typed \
            handle every reader and writer uses instead of the name. `col as usize` is its index in [`",
            stringify!($table), "`].")]
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        #[repr(u8)]
        pub enum $col {
            $( #[doc = $desc] $var, $($( #[doc = $desc] $more, )*)? )*
        }

        #[doc = concat!("The columns of `trajectory.csv` of a [`", stringify!($row), "`], in file order (indexed \
            by [`", stringify!($col), "`]): the scenario contract's columns, then extensions.")]
        pub const $table: [Column<$row>; $col::COUNT] = [
            $(
                Column {
                    name: { $(let $j = 0usize;)? $name },
                    unit: $unit,
                    description: $desc,
                    get: |$r: &$row| { $(let $j = 0usize;)? $get },
                },
                $($( Column {
                    name: { let $j = $col::$more as usize - $col::$var as usize; $name },
                    unit: $unit,
                    description: $desc,
                    get: |$r: &$row| { let $j = $col::$more as usize - $col::$var as usize; $get },
                }, )*)?
            )*
        ];

        impl $col {
            /// Every column, in file order.
            pub const ALL: [$col; $col::COUNT] = [ $( $col::$var, $($( $col::$more, )*)? )* ];
            /// Number of columns.
            pub const COUNT: usize = [ $( stringify!($var), $($( stringify!($more), )*)? )* ].len();
            /// Its entry in the table.
            pub const fn info(self) -> &'static Column<$row> {
                &$table[self as usize]
            }
            /// Header name.
            pub const fn name(self) -> &'static str {
                self.info().name
            }
            /// Unit.
            pub const fn unit(self) -> &'static str {
                self.info().unit
            }
            /// The value in `row`.
            #[inline]
            pub fn get(self, row: &$row) -> f64 {
                (self.info().get)(row)
            }
            /// The column with header name `name`.
            pub fn from_name(name: &str) -> Option<$col> {
                $col::ALL.into_iter().find(|c| c.name() == name)
            }
            /// For a column of a repeated entry, the entry's first column and the copy's index
            /// `j`; `None` for a column written once.
            pub const fn repeat(self) -> Option<($col, usize)> {
                match self {
                    $(
                        $($( $col::$more => Some(($col::$var, $col::$more as usize - $col::$var as usize)), )*)?
                        $col::$var => {
                            let repeated = false $( || { let _ = stringify!($j); true } )?;
                            if repeated { Some(($col::$var, 0)) } else { None }
                        }
                    )*
                }
            }
        }

        impl $crate::columns::Tabled for $row {
            const COLUMNS: &'static [Column<$row>] = &$table;
        }
    };
}
pub(crate) use columns;

/// The planar state's names ([`Family::STATE_NAMES`]) and inputs' ([`Family::INPUT_NAMES`]).
const S: &[&str] = Planar::STATE_NAMES;
const I: &[&str] = Planar::INPUT_NAMES;

columns! {
    Col, COLUMNS, Row;
    Time ("t") "s" "time" |r| r.t;
    X (S[0]) "m" "UAV position x" |r| r.state[0];
    Y (S[1]) "m" "UAV position y (altitude)" |r| r.state[1];
    Theta (S[2]) "rad" "UAV attitude theta" |r| r.state[2];
    Dm (S[3]) "m" "arm joint d_m" |r| r.state[3];
    De (S[4]) "m" "arm joint d_e" |r| r.state[4];
    XDot (S[5]) "m/s" "rate of x" |r| r.state[5];
    YDot (S[6]) "m/s" "rate of y" |r| r.state[6];
    ThetaDot (S[7]) "rad/s" "rate of theta" |r| r.state[7];
    DmDot (S[8]) "m/s" "rate of d_m" |r| r.state[8];
    DeDot (S[9]) "m/s" "rate of d_e" |r| r.state[9];
    XRef ("x_ref") "m" "reference x*" |r| r.reference.x.value;
    YRef ("y_ref") "m" "reference y*" |r| r.reference.y.value;
    DmRef ("d_m_ref") "m" "reference d_m*" |r| r.reference.d_m.value;
    DeRef ("d_e_ref") "m" "reference d_e*" |r| r.reference.d_e.value;
    ThetaC ("theta_c") "rad" "commanded attitude theta_c (NaN for open loop)" |r| r.control.theta_c;
    Thrust (I[0]) "N" "applied propeller thrust T" |r| r.applied.thrust;
    Flap (I[1]) "N" "applied flap force F" |r| r.applied.flap;
    Fm (I[2]) "N" "applied arm joint force f_m" |r| r.applied.f_m;
    Fe (I[3]) "N" "applied arm joint force f_e" |r| r.applied.f_e;
    Fc ("f_c") "N" "contact force f_c" |r| r.contact.force;
    Xe ("x_e") "m" "end-effector position x (p_e^i)" |r| r.effector[0];
    Ye ("y_e") "m" "end-effector position y (p_e^i)" |r| r.effector[1];
    Penetration ("penetration") "m" "penetration x_e - wall_x" |r| r.contact.penetration;
    PenetrationRate ("penetration_rate") "m/s" "rate of the penetration" |r| r.contact.penetration_rate;
    Contact ("contact") "" "1 in contact, 0 not" |r| if r.contact.active { 1.0 } else { 0.0 };
    ThrustCmd ("T_cmd") "N" "commanded T before clamping" |r| r.control.commanded.thrust;
    FlapCmd ("F_cmd") "N" "commanded F before clamping" |r| r.control.commanded.flap;
    FmCmd ("f_m_cmd") "N" "commanded f_m before clamping" |r| r.control.commanded.f_m;
    FeCmd ("f_e_cmd") "N" "commanded f_e before clamping" |r| r.control.commanded.f_e;
    VcX ("v_c_x") "N" "control vector v_c, x" |r| r.control.v_c[0];
    VcY ("v_c_y") "N" "control vector v_c, y" |r| r.control.v_c[1];
    Friction ("f_t") "N" "wall friction on the end effector" |r| r.friction;
    FUavX ("f_uav_x") "N" "disturbance force on the UAV, x" |r| r.external.uav[0];
    FUavY ("f_uav_y") "N" "disturbance force on the UAV, y" |r| r.external.uav[1];
    FEffX ("f_eff_x") "N" "disturbance force on the end effector, x" |r| r.external.effector[0];
    FEffY ("f_eff_y") "N" "disturbance force on the end effector, y" |r| r.external.effector[1];
    XMeas ("x_meas") "m" "x as measured at the latest control sample" |r| r.measured.state[0];
    YMeas ("y_meas") "m" "y as measured" |r| r.measured.state[1];
    ThetaMeas ("theta_meas") "rad" "theta as measured" |r| r.measured.state[2];
    DmMeas ("d_m_meas") "m" "d_m as measured" |r| r.measured.state[3];
    DeMeas ("d_e_meas") "m" "d_e as measured" |r| r.measured.state[4];
    FcRef ("f_c_ref") "N" "contact-force set point f_c* ([reference] f_c)" |r| r.reference.f_c.value;
    FcMeas ("f_c_meas") "N" "force sensor's contact-force reading at the latest control sample" |r| r.measured.contact_force;
    FcEst ("f_c_est") "N" "the law's contact-force estimate (NaN unless it estimates one)" |r| r.control.diagnostics.f_c_estimate;
    KEst ("k_est") "N/m" "the law's wall-stiffness estimate (NaN unless it estimates one)" |r| r.control.diagnostics.stiffness_estimate;
    TankEnergy ("tank_energy") "J" "energy in the law's tank (NaN unless it has one)" |r| r.control.diagnostics.tank_energy;
    WallX ("wall_x") "m" "wall position x_bar at t (moves with a moving wall; NaN without a wall)" |r| r.wall_x;
    DeCmd ("d_e_cmd") "m" "the d_e set point the law commanded where it is not d_e* (admittance: d_e* - x_a; guarded approach: its stroke end; NaN otherwise)" |r| r.control.diagnostics.d_e_command;
}

/// The columns the viewer draws (`view.html` and the live page's module, `crates/wasm`), in
/// file order.
pub const VIEWER: [Col; 19] = [
    Col::Time,
    Col::X,
    Col::Y,
    Col::Theta,
    Col::Dm,
    Col::De,
    Col::XRef,
    Col::YRef,
    Col::DmRef,
    Col::DeRef,
    Col::ThetaC,
    Col::Thrust,
    Col::Flap,
    Col::Fm,
    Col::Fe,
    Col::Fc,
    Col::Xe,
    Col::Ye,
    Col::Contact,
];

/// Names of `cols`, in a const context.
pub const fn names<const N: usize>(cols: [Col; N]) -> [&'static str; N] {
    let mut out = [""; N];
    let mut i = 0;
    while i < N {
        out[i] = cols[i].name();
        i += 1;
    }
    out
}

/// A row's numbers in [`COLUMNS`] order.
pub fn values(row: &Row) -> [f64; Col::COUNT] {
    Col::ALL.map(|c| c.get(row))
}

/// Append `row` as one CSV line (values in [`COLUMNS`] order, comma separated, newline
/// terminated) to `line`. f64's Display is the shortest representation that round-trips.
/// [`crate::RowWriter`] writes the same bytes (with [`crate::float::push_display_f64`]); this is
/// the plain form its tests compare with.
pub fn write_line(row: &Row, line: &mut String) {
    use std::fmt::Write as _;
    for (i, c) in COLUMNS.iter().enumerate() {
        if i > 0 {
            line.push(',');
        }
        let _ = write!(line, "{}", (c.get)(row));
    }
    line.push('\n');
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The header of `trajectory.csv`: the contract's columns first, extensions appended (never
    /// reordered, so older readers keep working).
    const HEADER: &str = "t,x,y,theta,d_m,d_e,x_dot,y_dot,theta_dot,d_m_dot,d_e_dot,x_ref,y_ref,d_m_ref,d_e_ref,\
theta_c,T,F,f_m,f_e,f_c,x_e,y_e,penetration,penetration_rate,contact,T_cmd,F_cmd,f_m_cmd,f_e_cmd,v_c_x,v_c_y,f_t,\
f_uav_x,f_uav_y,f_eff_x,f_eff_y,x_meas,y_meas,theta_meas,d_m_meas,d_e_meas,f_c_ref,f_c_meas,f_c_est,k_est,tank_energy,wall_x,\
d_e_cmd";

    #[test]
    fn the_header_is_unchanged_and_handles_index_the_table() {
        let names: Vec<&str> = COLUMNS.iter().map(|c| c.name).collect();
        assert_eq!(names.join(","), HEADER);
        for (i, c) in Col::ALL.iter().enumerate() {
            assert_eq!(*c as usize, i);
            assert_eq!(Col::from_name(c.name()), Some(*c));
        }
        assert_eq!(Col::from_name("nope"), None);
        assert_eq!(Col::Thrust.name(), "T");
        assert_eq!(Col::Time.unit(), "s");
    }
}
