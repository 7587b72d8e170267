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

/// `stoch/<id>/recorder`: answers with the flight recorder's last minute, a recording file's
/// bytes (`stoch-operator fetch-recording`). The recorder thread encodes and replies, so the
/// Zenoh callback only hands the query over and never waits.
pub fn declare_recorder(
    session: &zenoh::Session,
    keys: &Keys,
    requests: std::sync::mpsc::Sender<crate::recorder::writer::Request>,
) -> zenoh::Result<zenoh::query::Queryable<()>> {
    use crate::recorder::writer::Request;
    let key = keys.recorder();
    let reply_key = key.clone();
    session
        .declare_queryable(key)
        .callback(move |query| {
            let reply_key = reply_key.clone();
            let respond: crate::recorder::writer::Respond = Box::new(move |result| {
                let sent = match result {
                    Ok(bytes) => query
                        .reply(reply_key, bytes)
                        .encoding(crate::recorder::format::ENCODING)
                        .wait(),
                    Err(reason) => query.reply_err(reason).wait(),
                };
                if let Err(e) = sent {
                    tracing::warn!("answering a recorder query failed: {e}");
                }
            });
            if let Err(std::sync::mpsc::SendError(Request::Fetch(respond))) =
                requests.send(Request::Fetch(respond))
            {
                respond(Err("the robot's flight recorder has stopped".into()));
            }
        })
        .wait()
}
