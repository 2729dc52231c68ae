#include "parsers/collada/zae_reader.h"

#include <libxml/tree.h>

#include <set>
#include <vector>

#include "base/file_io.h"
#include "parsers/collada/collada_reader.h"
#include "parsers/common/resolver.h"
#include "parsers/common/xml_util.h"
#include "parsers/common/zip_archive.h"

namespace p25::parsers {
namespace {

bool EndsWithDae(const std::string& name) {
  return name.size() > 4 && FileExtension(name) == "dae";
}

// The root document's entry name from manifest.xml.
StatusOr<std::string> ManifestRoot(const ZipArchive& zip, const ZipEntry& manifest,
                                   const std::string& path, const DecodeLimits& limits) {
  P25_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, zip.Extract(manifest));
  const std::string name = path + "/" + manifest.name;
  P25_ASSIGN_OR_RETURN(XmlDocPtr doc, ParseXml(bytes.data(), bytes.size(), name, limits));
  xmlNode* root = xmlDocGetRootElement(doc.get());
  xmlNode* el = IsElement(root, "dae_root") ? root : nullptr;
  for (xmlNode* c = root ? root->children : nullptr; c && !el; c = c->next) {
    if (IsElement(c, "dae_root")) el = c;
  }
  if (!el) return CorruptDataError(name + ": no <dae_root> element");
  std::string uri = Text(el);
  auto entry = ResolveRelativeUri("", uri);
  if (!entry.ok()) {
    return CorruptDataError(Where(name, el) + ": <dae_root> " + entry.status().message());
  }
  return *entry;
}

}  // namespace

StatusOr<scene::Scene> ReadZae(const uint8_t* data, size_t size, const std::string& path,
                               const ReadOptions& options, scene::ReadReport* report) {
  P25_ASSIGN_OR_RETURN(ZipArchive zip, ZipArchive::Open(data, size, path, options.limits));
  std::string root;
  const ZipEntry* manifest = zip.Find("manifest.xml");
  if (manifest) {
    P25_ASSIGN_OR_RETURN(root, ManifestRoot(zip, *manifest, path, options.limits));
  } else {
    std::vector<std::string> top, nested;
    for (const ZipEntry& e : zip.entries()) {
      if (!EndsWithDae(e.name) || e.is_directory()) continue;
      (e.name.find('/') == std::string::npos ? top : nested).push_back(e.name);
    }
    const std::vector<std::string>& pick = top.empty() ? nested : top;
    if (pick.empty()) {
      return CorruptDataError(path + ": the archive has no manifest.xml and no .dae entry");
    }
    root = pick[0];
    if (pick.size() > 1 && report) {
      report->warnings.push_back(path + ": no manifest.xml and " + std::to_string(pick.size()) +
                                 " .dae entries; read '" + root + "'");
    }
  }
  const ZipEntry* dae = zip.Find(root);
  if (!dae) return CorruptDataError(path + ": root document '" + root + "' is not in the archive");
  P25_ASSIGN_OR_RETURN(std::vector<uint8_t> doc, zip.Extract(*dae));
  if (IsZip(doc.data(), doc.size())) {
    return UnsupportedError(path + ": root entry '" + root + "' is itself a ZIP archive; not read");
  }

  std::set<std::string> used = {dae->name};
  if (manifest) used.insert(manifest->name);
  const std::string prefix = path + "/";
  ReadOptions inner = options;
  inner.read_resource = [&](const std::string& resolved) -> StatusOr<std::vector<uint8_t>> {
    if (resolved.compare(0, prefix.size(), prefix) != 0) {
      return InvalidArgumentError("'" + resolved + "' is outside the archive");
    }
    std::string name = resolved.substr(prefix.size());
    const ZipEntry* e = zip.Find(name);
    if (!e) return CorruptDataError("no entry '" + name + "' in " + path);
    if (e->size > options.limits.max_input_bytes) {
      return ResourceLimitError("entry '" + name + "' is larger than the input limit");
    }
    used.insert(name);
    return zip.Extract(*e);
  };
  P25_ASSIGN_OR_RETURN(scene::Scene s,
                       ReadCollada(doc.data(), doc.size(), prefix + root, inner, report));
  s.source_path = path;
  if (report) {
    for (const ZipEntry& e : zip.entries()) {
      if (!e.is_directory() && !used.count(e.name)) {
        report->skipped.push_back(path + ": archive entry '" + e.name +
                                  "' is not used by the scene; not read");
      }
    }
  }
  return s;
}

}  // namespace p25::parsers
