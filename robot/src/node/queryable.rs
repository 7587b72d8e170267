//! `stoch/<id>/info`: robot id, versions, protocol version and the effective configuration.
//!
//! Selector parameters: `brief` leaves the configuration out (the operator uses it to time
//! round trips), `json` answers in JSON. `stoch/<id>/json/info` always answers in JSON.

use stoch_protocol::status::Info;
use stoch_protocol::{Format, Keys, WireMessage};
use zenoh::Wait;

/// Both queryables; dropping them undeclares them.
pub struct InfoQueryables {
    _postcard: zenoh::query::Queryable<()>,
    _json: zenoh::query::Queryable<()>,
}

fn answer(query: &zenoh::query::Query, info: &Info, brief_info: &Info, default_format: Format) {
    let parameters = query.parameters().as_str();
    let has = |word: &str| {
        parameters
            .split(['&', ';'])
            .any(|p| p == word || p.starts_with(&format!("{word}=")))
    };
    let format = if has("json") {
        Format::Json
    } else {
        default_format
    };
    let chosen = if has("brief") { brief_info } else { info };
    match chosen.encode(format) {
        Ok(bytes) => {
            if let Err(e) = query
                .reply(query.key_expr().clone(), bytes)
                .encoding(Info::encoding(format))
                .wait()
            {
                tracing::warn!("answering an info query failed: {e}");
            }
        }
        Err(e) => tracing::error!("cannot encode the info reply: {e}"),
    }
}

pub fn declare(session: &zenoh::Session, keys: &Keys, info: Info) -> zenoh::Result<InfoQueryables> {
    let brief = Info {
        config_toml: String::new(),
        ..info.clone()
    };
    let (info_a, brief_a) = (info.clone(), brief.clone());
    let postcard = session
        .declare_queryable(keys.info())
        .callback(move |query| answer(&query, &info_a, &brief_a, Format::Postcard))
        .wait()?;
    let json = session
        .declare_queryable(keys.json("info"))
        .callback(move |query| answer(&query, &info, &brief, Format::Json))
        .wait()?;
    Ok(InfoQueryables {
        _postcard: postcard,
        _json: json,
    })
}
