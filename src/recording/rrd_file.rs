//! The RRD file of a recording: its stores (the blueprint that lays out the viewer, then the
//! recording), each store's info, its chunks and the RRD footer, written so that the same run
//! gives the same file byte for byte: rerun's own footer lists a store's columns in hash-map
//! order, this one in sorted order, and it indexes the recording's store only.

use std::path::Path;

use rerun::external::arrow::datatypes::Schema as ArrowSchema;
use rerun::external::re_log_encoding::{
    Encoder, EncodingOptions, RawRrdManifest, RrdFooter, RrdManifestBuilder, ToTransport,
};
use rerun::external::re_log_types::{
    BlueprintActivationCommand, LogMsg, SetStoreInfo, StoreId, StoreInfo, StoreKind, StoreSource,
};
use rerun::log::{Chunk, RowId};

/// One store of the file and its chunks.
pub struct Store<'a> {
    /// Its id (kind, application, recording).
    pub id: &'a StoreId,
    /// Its chunks, in order.
    pub chunks: &'a [Chunk],
}

/// The store-info message of `id`.
pub fn store_info(id: &StoreId) -> LogMsg {
    LogMsg::SetStoreInfo(SetStoreInfo {
        row_id: RowId::from_u128(1).as_tuid(),
        info: StoreInfo::new(id.clone(), StoreSource::Other("mammoth".into())),
    })
}

/// The RRD file of `stores` (a blueprint store first is made the application's default and
/// active layout).
pub fn encode(stores: &[Store<'_>]) -> Result<Vec<u8>, String> {
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let compression = EncodingOptions::PROTOBUF_COMPRESSED.compression;
    let mut encoder = Encoder::local().map_err(|e| err(&e))?;
    let mut manifests = std::collections::HashMap::new();
    for store in stores {
        encoder.append(&store_info(store.id)).map_err(|e| err(&e))?;
        let mut manifest = RrdManifestBuilder::default();
        for chunk in store.chunks {
            let msg =
                LogMsg::ArrowMsg(store.id.clone(), chunk.to_arrow_msg().map_err(|e| err(&e))?);
            let transport = msg.to_transport(compression).map_err(|e| err(&e))?;
            // SAFETY: (an API contract, not memory safety) the message is compressed as the
            // encoder's own options say.
            let (span, size) = unsafe { encoder.append_transport_without_footer(&transport) }
                .map_err(|e| err(&e))?;
            let batch = chunk.to_chunk_batch().map_err(|e| err(&e))?;
            manifest.append(&batch, span, size).map_err(|e| err(&e))?;
        }
        if store.id.kind() == StoreKind::Blueprint {
            encoder
                .append(&LogMsg::BlueprintActivationCommand(activation(store.id)))
                .map_err(|e| err(&e))?;
        }
        // The footer indexes the recording's store alone: it holds its manifests in a hash map,
        // whose order would change the file from run to run with two. The layout's few chunks
        // are read from the stream.
        if store.id.kind() != StoreKind::Recording {
            continue;
        }
        let mut raw = manifest.build(store.id.clone()).map_err(|e| err(&e))?;
        let mut fields: Vec<_> = raw.sorbet_schema.fields().iter().cloned().collect();
        fields.sort_by(|a, b| a.name().cmp(b.name()));
        raw.sorbet_schema =
            ArrowSchema::new_with_metadata(fields, raw.sorbet_schema.metadata().clone());
        raw.sorbet_schema_sha256 = RawRrdManifest::compute_sorbet_schema_sha256(&raw.sorbet_schema)
            .map_err(|e| err(&e))?;
        manifests.insert(store.id.clone(), raw);
    }
    let footer = RrdFooter { manifests };
    // SAFETY: (an API contract) the footer catalogues exactly the chunks written above, at the
    // spans the encoder reported; tests read it back and check it.
    unsafe { encoder.finish_with_custom_footer(&footer) }.map_err(|e| err(&e))?;
    encoder.into_inner().map_err(|e| err(&e))
}

/// Make blueprint `id` the default and active layout of its application.
pub fn activation(id: &StoreId) -> BlueprintActivationCommand {
    BlueprintActivationCommand {
        blueprint_id: id.clone(),
        make_active: true,
        make_default: true,
    }
}

/// Every message of a recording file, decoded (for tests and tools).
pub fn read_messages(path: &Path) -> Result<Vec<LogMsg>, String> {
    use rerun::external::re_log_encoding::DecoderApp;
    let file = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    DecoderApp::decode_eager(std::io::BufReader::new(file))
        .map_err(|e| e.to_string())?
        .map(|m| m.map_err(|e| e.to_string()))
        .collect()
}

/// The chunks of `kind`'s store in a recording file, decoded (for tests and tools).
pub fn read_store(path: &Path, kind: StoreKind) -> Result<Vec<Chunk>, String> {
    let mut out = Vec::new();
    for msg in read_messages(path)? {
        if let LogMsg::ArrowMsg(id, a) = msg
            && id.kind() == kind
        {
            out.push(Chunk::from_arrow_msg(&a).map_err(|e| e.to_string())?);
        }
    }
    Ok(out)
}

/// The chunks of the recording store of a recording file.
pub fn read_chunks(path: &Path) -> Result<Vec<Chunk>, String> {
    read_store(path, StoreKind::Recording)
}
