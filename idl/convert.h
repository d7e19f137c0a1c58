// One-to-one conversion between the plain API structs (idl/api.h) and the fastddsgen wire types.
// Request and reply headers (client id, request id, deadline) are the transport's business and
// are left untouched here.
#pragma once

#include "Caption.h"
#include "Ingest.h"
#include "Retrieval.h"
#include "Status.h"
#include "idl/api.h"

namespace clasp::wire {

/// Plain status <-> wire status code.
clasp_wire::StatusCode to_wire(api::Status s);
api::Status from_wire(clasp_wire::StatusCode s);

/// Reply info <-> the status part of a ReplyHeader (client id and request id untouched).
void to_wire(const api::ReplyInfo& in, clasp_wire::ReplyHeader& out);
api::ReplyInfo from_wire(const clasp_wire::ReplyHeader& in);

void to_wire(const api::Trajectory& in, clasp_wire::Trajectory& out);
api::Trajectory from_wire(const clasp_wire::Trajectory& in);

void to_wire(const api::RetrieveRequest& in, clasp_wire::RetrieveRequest& out);
api::RetrieveRequest from_wire(const clasp_wire::RetrieveRequest& in);
void to_wire(const api::RetrieveReply& in, clasp_wire::RetrieveReply& out);
api::RetrieveReply from_wire(const clasp_wire::RetrieveReply& in);

void to_wire(const api::CaptionRequest& in, clasp_wire::CaptionRequest& out);
api::CaptionRequest from_wire(const clasp_wire::CaptionRequest& in);
void to_wire(const api::CaptionReply& in, clasp_wire::CaptionReply& out);
api::CaptionReply from_wire(const clasp_wire::CaptionReply& in);

void to_wire(const api::IngestRequest& in, clasp_wire::IngestRequest& out);
api::IngestRequest from_wire(const clasp_wire::IngestRequest& in);
void to_wire(const api::IngestReply& in, clasp_wire::IngestReply& out);
api::IngestReply from_wire(const clasp_wire::IngestReply& in);

void to_wire(const api::StatusReply& in, clasp_wire::StatusReply& out);
api::StatusReply from_wire(const clasp_wire::StatusReply& in);
void to_wire(const api::ServerStatus& in, clasp_wire::ServerStatus& out);
api::ServerStatus from_wire(const clasp_wire::ServerStatus& in);

}  // namespace clasp::wire
