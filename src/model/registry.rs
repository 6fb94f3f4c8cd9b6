//! Muscle kinds that the program registers at run time, so a model file can name them:
//! `dynamics: Custom(kind: "rigid_tendon_hill", parameters: (fmax: 300.0, ...))`.

use std::collections::BTreeMap;
use std::fmt;

use serde::de::DeserializeOwned;

use crate::muscle::MuscleDynamics;
use crate::Result;

type Builder = Box<dyn Fn(ron::Value) -> std::result::Result<Box<dyn MuscleDynamics>, String> + Send + Sync>;

/// The muscle kinds a model file may name with `Custom(kind: ..)`, each with the function that
/// builds a muscle from its parameters.
///
/// ```
/// use myoinverse::model::MuscleRegistry;
/// # use myoinverse::muscle::WintersStarkMuscle;
/// # #[derive(serde::Deserialize)] struct Parameters { fmax: f64 }
/// # fn build(p: Parameters) -> myoinverse::Result<WintersStarkMuscle> { unimplemented!() }
/// let mut registry = MuscleRegistry::new();
/// registry.register("my_muscle", build);
/// // Model::from_file_with("model.ron", &registry)
/// ```
#[derive(Default)]
pub struct MuscleRegistry {
    kinds: BTreeMap<String, Builder>,
}

impl fmt::Debug for MuscleRegistry {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("MuscleRegistry")
            .field("kinds", &self.kinds.keys())
            .finish()
    }
}

impl MuscleRegistry {
    /// A registry with no kinds.
    pub fn new() -> Self {
        Self::default()
    }

    /// Registers kind `kind`: its `parameters` are deserialised into `P` (serde; use
    /// `#[serde(deny_unknown_fields)]` so a misspelt parameter is an error) and given to `build`.
    /// A kind registered twice keeps the later builder.
    pub fn register<P, M, F>(&mut self, kind: &str, build: F) -> &mut Self
    where
        P: DeserializeOwned,
        M: MuscleDynamics + 'static,
        F: Fn(P) -> Result<M> + Send + Sync + 'static,
    {
        let builder: Builder = Box::new(move |value: ron::Value| {
            let parameters: P = value.into_rust().map_err(|e| format!("parameters: {e}"))?;
            build(parameters)
                .map(|m| Box::new(m) as Box<dyn MuscleDynamics>)
                .map_err(|e| e.to_string())
        });
        self.kinds.insert(kind.to_string(), builder);
        self
    }

    /// The registered kinds, sorted.
    pub fn kinds(&self) -> impl Iterator<Item = &str> {
        self.kinds.keys().map(String::as_str)
    }

    /// Builds a muscle of kind `kind` from `parameters`; the message says what is wrong.
    pub(crate) fn build(
        &self,
        kind: &str,
        parameters: ron::Value,
    ) -> std::result::Result<Box<dyn MuscleDynamics>, String> {
        let builder = self.kinds.get(kind).ok_or_else(|| {
            let known: Vec<&str> = self.kinds().collect();
            if known.is_empty() {
                format!(
                    "unknown muscle kind `{kind}`: no custom kinds are registered (a program registers \
                     them with MuscleRegistry and loads the model with Model::from_file_with)"
                )
            } else {
                format!("unknown muscle kind `{kind}`; registered kinds: {}", known.join(", "))
            }
        })?;
        builder(parameters)
    }
}
