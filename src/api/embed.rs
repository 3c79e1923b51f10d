//! One embedded view (the `<linkfish-view>` element of course notes, and `linkfish snapshot`):
//! the state it shows and which view, read from the same `key=value` pairs as the explorer's
//! URL so that an element's attributes, a link and the CLI accept exactly the same values with
//! the same messages.
//!
//! The pairs are those of [`PageState::parse`] (`n`, `b`, `k`, `theta0`, `speed`, `t`, `bmin`,
//! `bmax`, `kmin`, `kmax`), parsed by it, plus `view`, one of [`views`] (default `map`). The
//! page-only keys `embed` and `views` are refused: an element shows one view and is always
//! compact.

use crate::error::{Error, quoted};
use crate::state::{FieldError, KEYS, PageState, VIEWS};

/// The page-only keys an element does not take.
const PAGE_ONLY: [&str; 2] = ["embed", "views"];

/// The keys of an embedded view: `view`, then the page's [`KEYS`] but `embed` and `views` (the
/// page's own layout).
pub fn keys() -> Vec<&'static str> {
    std::iter::once("view")
        .chain(KEYS.iter().copied().filter(|k| !PAGE_ONLY.contains(k)))
        .collect()
}

/// Views an embedded element shows beyond the page's sections ([`VIEWS`]): `verdict`, the
/// verdict line on its own.
pub const EXTRA_VIEWS: [&str; 1] = ["verdict"];

/// The view shown when none is named.
pub const DEFAULT_VIEW: &str = "map";

/// Every view an embedded element can show: the page's [`VIEWS`] (so a view added to the page
/// is embeddable at once), then [`EXTRA_VIEWS`].
pub fn views() -> Vec<&'static str> {
    VIEWS.iter().chain(EXTRA_VIEWS.iter()).copied().collect()
}

/// The state and the view of one embedded element.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct EmbedState {
    /// The parameters, exactly as the page's URL would give them.
    pub state: PageState,
    /// The view shown, one of [`views`].
    pub view: String,
}

impl EmbedState {
    /// Parses `key=value` pairs joined by `&` (a URL query, with or without `?`). Never fails as
    /// a whole: every rejected value is listed (with the same field names and messages as
    /// [`PageState::parse`]) and keeps its default, so a caller can show every error and
    /// decide itself whether to draw.
    pub fn parse(query: &str) -> (EmbedState, Vec<FieldError>) {
        let mut view = DEFAULT_VIEW.to_string();
        let mut errors = Vec::new();
        let mut rest = form_urlencoded::Serializer::new(String::new());
        let trimmed = query.trim_start_matches(['?', '#']);
        // Longer queries are refused whole by PageState::parse (MAX_QUERY_LENGTH).
        let pairs = if query.len() > crate::state::MAX_QUERY_LENGTH {
            ""
        } else {
            trimmed
        };
        for (key, value) in form_urlencoded::parse(pairs.as_bytes()) {
            match &*key {
                "view" => {
                    let known = views();
                    if known.contains(&&*value) {
                        view = value.into_owned();
                    } else {
                        errors.push(FieldError {
                            field: "view".into(),
                            message: Error::input(
                                "view",
                                quoted(&value),
                                format!("must be one of {}", known.join(", ")),
                            )
                            .to_string(),
                        });
                    }
                }
                k if PAGE_ONLY.contains(&k) => errors.push(FieldError {
                    field: k.into(),
                    message: Error::input(
                        "key",
                        quoted(k),
                        "belongs to the explorer page; an embedded element shows one view, named by view",
                    )
                    .to_string(),
                }),
                k if KEYS.contains(&k) => {
                    rest.append_pair(k, &value);
                }
                _ => errors.push(FieldError {
                    field: "query".into(),
                    message: Error::input(
                        "key",
                        quoted(&key),
                        format!("is not one of {}", keys().join(", ")),
                    )
                    .to_string(),
                }),
            }
        }
        let joined = if query.len() > crate::state::MAX_QUERY_LENGTH {
            query.to_string()
        } else {
            rest.finish()
        };
        let (state, page_errors) = PageState::parse(&joined);
        errors.extend(page_errors);
        (EmbedState { state, view }, errors)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn view_and_state() {
        let (e, errors) = EmbedState::parse("view=snapshots&n=3&b=0.2&k=0.8&theta0=0.01,-0.02");
        assert!(errors.is_empty(), "{errors:?}");
        assert_eq!(e.view, "snapshots");
        assert_eq!(e.state.links, 3);
        assert_eq!(e.state.k, vec![0.8, 0.8]);
    }

    #[test]
    fn default_view_is_the_map() {
        let (e, errors) = EmbedState::parse("");
        assert!(errors.is_empty());
        assert_eq!(e.view, "map");
        assert_eq!(e.state, PageState::default());
    }

    #[test]
    fn the_page_and_the_element_share_messages() {
        let (_, page) = PageState::parse("b=-1&k=x");
        let (_, element) = EmbedState::parse("view=eigen&b=-1&k=x");
        assert_eq!(page, element);
        assert!(element[0].message.contains("invalid b = -1"), "{element:?}");
    }

    #[test]
    fn bad_views_and_page_keys_are_errors() {
        let (e, errors) = EmbedState::parse("view=<svg/onload=alert(1)>&embed&views=map");
        assert_eq!(e.view, "map");
        let fields: Vec<&str> = errors.iter().map(|e| e.field.as_str()).collect();
        assert_eq!(fields, ["view", "embed", "views"]);
        assert!(errors[0].message.contains("'<svg/onload=alert(1)>'"));
        assert!(
            errors[0].message.contains("verdict"),
            "{}",
            errors[0].message
        );
        for e in &errors {
            assert!(!e.message.contains('\n'));
        }
    }

    #[test]
    fn unknown_keys_are_errors_naming_the_keys() {
        let (_, errors) = EmbedState::parse("view=map&theta=0.1&b=0.3");
        assert_eq!(errors.len(), 1, "{errors:?}");
        assert_eq!(errors[0].field, "query");
        assert_eq!(
            errors[0].message,
            "invalid key = 'theta': is not one of view, n, b, k, theta0, speed, t, bmin, bmax, kmin, kmax, hydro, gap"
        );
    }

    #[test]
    fn per_joint_messages_fit_the_chain() {
        let (_, errors) = EmbedState::parse("n=1&theta0=0.1");
        assert_eq!(
            errors[0].message,
            "invalid theta0 = 1 value: 1 link has no joint, so no value"
        );
        let (_, errors) = EmbedState::parse("n=2&k=0.1,0.2");
        assert_eq!(
            errors[0].message,
            "invalid k = 2 values: 2 links have one joint: one value"
        );
        let (_, errors) = EmbedState::parse("n=4&theta0=0.1,0.2");
        assert_eq!(
            errors[0].message,
            "invalid theta0 = 2 values: 4 links need one value or exactly 3 values"
        );
    }

    #[test]
    fn every_page_view_is_embeddable() {
        for v in VIEWS.iter().chain(EXTRA_VIEWS.iter()) {
            let (e, errors) = EmbedState::parse(&format!("view={v}"));
            assert!(errors.is_empty(), "{v}: {errors:?}");
            assert_eq!(e.view, *v);
        }
    }

    #[test]
    fn overlong_queries_are_refused_whole() {
        let long = format!("view=map&b={}", "1".repeat(5000));
        let (e, errors) = EmbedState::parse(&long);
        assert_eq!(e.state, PageState::default());
        assert_eq!(errors.len(), 1);
        assert_eq!(errors[0].field, "query");
    }
}
