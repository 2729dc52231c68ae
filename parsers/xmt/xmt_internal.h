// Internal to parsers/xmt: descriptor parsing on a live libxml2 tree (used by the reader to
// validate, with line numbers, and by ParseXmtDescriptors on re-parsed Extras).
#pragma once

#include <libxml/tree.h>

#include <string>
#include <vector>

#include "base/limits.h"
#include "base/status.h"
#include "parsers/xmt/xmt_descriptors.h"

namespace p25::parsers::xmt_internal {

// Parses <InitialObjectDescriptor>. `file` prefixes messages.
Status ParseIod(const xmlNode* iod, const std::string& file, XmtInitialObjectDescriptor* out);
// Parses one <ObjectDescriptor>.
Status ParseOd(const xmlNode* od, const std::string& file, double begin, XmtObjectDescriptor* out);
// Appends every ObjectDescriptor of the ObjectDescriptorUpdate commands that are children of
// `container` (a <par> or an ObjectDescriptorUpdate itself). `begin` is the par's time.
Status CollectOdUpdates(const xmlNode* container, const std::string& file, double begin,
                        const DecodeLimits& limits, std::vector<XmtObjectDescriptor>* out);

// "begin" attribute of a <par> (seconds); 0 when absent. Errors on a non-number.
Status ParBegin(const xmlNode* par, const std::string& file, double* out);

// Serialized `n` without the child element named `drop_child` (used for BitWrapper shells and
// emptied <Scene> containers).
std::string SerializeWithout(xmlNode* n, const xmlNode* drop_child);

}  // namespace p25::parsers::xmt_internal
