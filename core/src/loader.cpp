// PluginLoader: search paths, dlopen with RTLD_NOW, descriptor checks, instance lifetime.
#include "skillab/loader.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <set>
#include <sstream>

#include <dlfcn.h>
#include <unistd.h>

#include "skillab/process.hpp"

#ifndef SKILLAB_INSTALL_PLUGIN_DIR
#define SKILLAB_INSTALL_PLUGIN_DIR "/usr/local/lib/skillab/plugins"
#endif

namespace fs = std::filesystem;

namespace skillab {

std::string_view plugin_error_name(PluginErrorKind k) {
  switch (k) {
    case PluginErrorKind::NotFound:
      return "not found";
    case PluginErrorKind::MissingPath:
      return "missing path";
    case PluginErrorKind::NotSharedObject:
      return "not a shared object";
    case PluginErrorKind::NoDescriptor:
      return "no descriptor";
    case PluginErrorKind::BadMagic:
      return "bad magic";
    case PluginErrorKind::BadStructSize:
      return "bad struct size";
    case PluginErrorKind::BuildMismatch:
      return "build mismatch";
    case PluginErrorKind::AbiMismatch:
      return "ABI version mismatch";
    case PluginErrorKind::WrongKind:
      return "wrong kind";
    case PluginErrorKind::BadDescriptor:
      return "bad descriptor";
    case PluginErrorKind::Conflict:
      return "conflicting plugins";
    case PluginErrorKind::CreateReturnedNull:
      return "create returned null";
    case PluginErrorKind::CreateFailed:
      return "create failed";
  }
  return "?";
}

// How a plugin's library is opened. Under AddressSanitizer it also stays mapped after dlclose
// (RTLD_NODELETE): the leak check runs at exit, after the plugins are unloaded, and a leak inside a
// library a plugin pulled in (Debian's libOSMesa never frees part of a context) keeps the frames of
// that library, which the suppressions in tests/sanitizers/lsan.supp match, only while it is
// mapped.
#if defined(__SANITIZE_ADDRESS__)
#define SKILLAB_KEEP_MAPPED RTLD_NODELETE
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SKILLAB_KEEP_MAPPED RTLD_NODELETE
#endif
#endif
#ifndef SKILLAB_KEEP_MAPPED
#define SKILLAB_KEEP_MAPPED 0
#endif
static constexpr int kDlopenFlags = RTLD_NOW | RTLD_LOCAL | SKILLAB_KEEP_MAPPED;

// File name a plugin is built as: "skillab_<kind>_<name>.so".
static std::string plugin_file_name(PluginKind kind, std::string_view name) {
  return "skillab_" + std::string(kind_name(kind)) + "_" + std::string(name) + ".so";
}

struct PluginLoader::Library {
  void* handle = nullptr;
  const skillab_plugin* desc = nullptr;
  fs::path path;
  ~Library() {
    if (handle) ::dlclose(handle);
  }
};

namespace {

fs::path executable_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

struct Checked {
  PluginErrorKind error{};
  bool ok = false;
  std::string reason;
};

// Checks every descriptor field; `expect` may be null to accept any kind.
Checked check_descriptor(const skillab_plugin* d, const PluginKind* expect) {
  auto bad = [](PluginErrorKind k, std::string r) { return Checked{k, false, std::move(r)}; };
  if (d == nullptr)
    return bad(PluginErrorKind::NoDescriptor, "the descriptor function returned null");
  if (d->magic != kPluginMagic) {
    std::ostringstream s;
    s << "bad magic 0x" << std::hex << d->magic << " (expected 0x" << kPluginMagic
      << "): not a skillab plugin";
    return bad(PluginErrorKind::BadMagic, s.str());
  }
  if (d->struct_size != sizeof(skillab_plugin))
    return bad(PluginErrorKind::BadStructSize, "descriptor struct size " +
                                                   std::to_string(d->struct_size) + ", expected " +
                                                   std::to_string(sizeof(skillab_plugin)));
  if (d->abi_version != kPluginAbiVersion)
    return bad(PluginErrorKind::AbiMismatch,
               "built for plugin ABI version " + std::to_string(d->abi_version) +
                   ", this skillab uses version " + std::to_string(kPluginAbiVersion) +
                   ": rebuild the plugin against the installed headers");
  if (!d->build || std::strcmp(d->build, kBuildSignature) != 0)
    return bad(PluginErrorKind::BuildMismatch,
               "built with '" + std::string(d->build ? d->build : "(none)") +
                   "', this skillab with '" + kBuildSignature +
                   "': rebuild the plugin with the same Eigen and compiler flags (-march; the "
                   "skillab::kernel target passes them on)");
  PluginKind k;
  if (!parse_kind(kind_name(static_cast<PluginKind>(d->kind)), k))
    return bad(PluginErrorKind::WrongKind, "unknown kind number " + std::to_string(d->kind));
  if (expect && k != *expect)
    return bad(PluginErrorKind::WrongKind, "is a " + std::string(kind_name(k)) + " plugin, but a " +
                                               std::string(kind_name(*expect)) + " was requested");
  if (!d->name || !*d->name || !d->version || !*d->version || !d->create || !d->destroy)
    return bad(PluginErrorKind::BadDescriptor,
               "descriptor has an empty name or version, or a null create/destroy");
  return Checked{{}, true, ""};
}

}  // namespace

PluginLoader::PluginLoader(std::vector<fs::path> config_paths) {
  if (const char* env = std::getenv("SKILLAB_PLUGIN_PATH")) {
    std::string s = env;
    std::size_t start = 0;
    while (start <= s.size()) {
      const std::size_t colon = s.find(':', start);
      const std::string part =
          s.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
      if (!part.empty()) paths_.emplace_back(part);
      if (colon == std::string::npos) break;
      start = colon + 1;
    }
  }
  for (auto& p : config_paths) paths_.push_back(std::move(p));
  auto add = [this](const fs::path& p) {
    if (std::find(paths_.begin(), paths_.end(), p) == paths_.end()) paths_.push_back(p);
  };
  const fs::path exe = executable_dir();
  if (!exe.empty()) add((exe / ".." / "lib" / "skillab" / "plugins").lexically_normal());
  // Beside the core library: an install into any prefix finds its own plugins (also from Python,
  // whose program lives elsewhere), before the prefix this build was configured for.
  if (const fs::path lib = core_library_dir(); !lib.empty()) add(lib / "skillab" / "plugins");
  add(SKILLAB_INSTALL_PLUGIN_DIR);
}

PluginLoader::~PluginLoader() = default;

std::string PluginLoader::context(PluginKind kind, const std::string& name,
                                  const fs::path& resolved) const {
  std::ostringstream s;
  s << "\n  requested: " << kind_name(kind) << " '" << name << "'";
  s << "\n  resolved path: " << (resolved.empty() ? "(none)" : resolved.string());
  s << "\n  searched:";
  for (const auto& p : paths_)
    s << "\n    " << p.string() << (fs::is_directory(p) ? "" : " (missing)");
  s << "\n  found " << kind_name(kind) << " plugins:";
  bool any = false;
  for (const auto& f : found_)
    if (f.kind == kind) {
      s << " " << f.name;
      any = true;
    }
  if (!any) s << " (none)";
  return s.str();
}

void PluginLoader::scan() {
  found_.clear();
  rejected_.clear();
  std::set<fs::path> seen;
  for (const auto& dir : paths_) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      const std::string fname = e.path().filename().string();
      if (fname.rfind("skillab_", 0) == 0 && e.path().extension() == ".so")
        files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      const fs::path canon = fs::weakly_canonical(f, ec);
      if (!seen.insert(canon).second) continue;
      void* h = ::dlopen(f.c_str(), kDlopenFlags);
      if (!h) {
        const char* err = ::dlerror();
        rejected_.push_back({f, std::string("dlopen failed: ") + (err ? err : "?")});
        continue;
      }
      using Fn = const skillab_plugin* (*)();
      auto fn = reinterpret_cast<Fn>(::dlsym(h, SKILLAB_PLUGIN_SYMBOL));
      if (!fn) {
        rejected_.push_back({f, "exports no " SKILLAB_PLUGIN_SYMBOL " symbol"});
        ::dlclose(h);
        continue;
      }
      const skillab_plugin* d = fn();
      const Checked c = check_descriptor(d, nullptr);
      if (!c.ok) {
        rejected_.push_back({f, c.reason});
        ::dlclose(h);
        continue;
      }
      PluginInfo info{static_cast<PluginKind>(d->kind), d->name, d->version, f};
      ::dlclose(h);
      auto same = std::find_if(found_.begin(), found_.end(), [&](const PluginInfo& o) {
        return o.kind == info.kind && o.name == info.name;
      });
      if (same != found_.end()) {
        if (same->version == info.version)
          rejected_.push_back(
              {f, "duplicate of " + same->path.string() + " (same version; first kept)"});
        else
          rejected_.push_back({f, "conflicts with " + same->path.string() + ": version " +
                                      info.version + " against " + same->version});
        continue;
      }
      found_.push_back(std::move(info));
    }
  }
}

std::shared_ptr<PluginLoader::Library> PluginLoader::open(PluginKind kind,
                                                          const std::string& name) {
  for (const auto& lib : cache_)
    if (lib->desc->kind == static_cast<std::uint32_t>(kind) &&
        (lib->desc->name == name || lib->path == fs::path(name)))
      return lib;

  const bool is_path = name.find('/') != std::string::npos || name.ends_with(".so");
  fs::path resolved;
  std::vector<fs::path> candidates;
  if (is_path) {
    if (!fs::exists(name))
      throw PluginError(PluginErrorKind::MissingPath,
                        "plugin file does not exist" + context(kind, name, name));
    resolved = name;
  } else {
    const std::string fname = plugin_file_name(kind, name);
    for (const auto& dir : paths_)
      if (fs::exists(dir / fname)) candidates.push_back(dir / fname);
    if (candidates.empty()) {
      if (found_.empty() && rejected_.empty()) scan();
      // A file under another name may still declare this plugin.
      for (const auto& f : found_)
        if (f.kind == kind && f.name == name) candidates.push_back(f.path);
    }
    if (candidates.empty()) {
      if (found_.empty() && rejected_.empty()) scan();
      std::string msg = "no " + std::string(kind_name(kind)) + " plugin named '" + name +
                        "' (looked for " + fname + ")";
      std::vector<std::string> names;
      for (const auto& f : found_)
        if (f.kind == kind) names.push_back(f.name);
      const std::string near = nearest_word(name, names);
      if (!near.empty()) msg += "; did you mean '" + near + "'?";
      throw PluginError(PluginErrorKind::NotFound, msg + context(kind, name, {}));
    }
    resolved = candidates.front();
  }

  auto lib = std::make_shared<Library>();
  lib->path = resolved;
  ::dlerror();
  lib->handle = ::dlopen(resolved.c_str(), kDlopenFlags);
  if (!lib->handle) {
    const char* err = ::dlerror();
    throw PluginError(PluginErrorKind::NotSharedObject,
                      std::string("cannot load the file as a shared object: ") + (err ? err : "?") +
                          context(kind, name, resolved));
  }
  using Fn = const skillab_plugin* (*)();
  auto fn = reinterpret_cast<Fn>(::dlsym(lib->handle, SKILLAB_PLUGIN_SYMBOL));
  if (!fn)
    throw PluginError(PluginErrorKind::NoDescriptor,
                      "the file exports no " SKILLAB_PLUGIN_SYMBOL
                      " symbol (was it built with SKILLAB_PLUGIN(...)?)" +
                          context(kind, name, resolved));
  lib->desc = fn();
  const Checked c = check_descriptor(lib->desc, &kind);
  if (!c.ok) throw PluginError(c.error, c.reason + context(kind, name, resolved));
  if (!is_path && lib->desc->name != name)
    throw PluginError(PluginErrorKind::BadDescriptor, "the file declares the name '" +
                                                          std::string(lib->desc->name) + "'" +
                                                          context(kind, name, resolved));

  // Another candidate with the same name but a different version is a conflict.
  for (std::size_t i = 1; i < candidates.size(); ++i) {
    void* h = ::dlopen(candidates[i].c_str(), kDlopenFlags);
    if (!h) continue;
    auto f2 = reinterpret_cast<Fn>(::dlsym(h, SKILLAB_PLUGIN_SYMBOL));
    const skillab_plugin* d2 = f2 ? f2() : nullptr;
    const bool conflict = d2 && check_descriptor(d2, &kind).ok && d2->name == name &&
                          std::strcmp(d2->version, lib->desc->version) != 0;
    const std::string v2 = conflict ? d2->version : "";
    ::dlclose(h);
    if (conflict)
      throw PluginError(
          PluginErrorKind::Conflict,
          "two different plugins claim this name: version " + std::string(lib->desc->version) +
              " at " + resolved.string() + " and version " + v2 + " at " + candidates[i].string() +
              "; remove one or reorder SKILLAB_PLUGIN_PATH" + context(kind, name, resolved));
  }
  cache_.push_back(lib);
  return lib;
}

PluginInfo PluginLoader::resolve(PluginKind kind, const std::string& name) {
  auto lib = open(kind, name);
  return PluginInfo{kind, lib->desc->name, lib->desc->version, lib->path};
}

std::shared_ptr<void> PluginLoader::create_raw(PluginKind kind, const std::string& name,
                                               const PluginArgs& args) {
  std::shared_ptr<Library> lib = open(kind, name);
  void* raw = nullptr;
  try {
    raw = lib->desc->create(&args);
  } catch (const ConfigError&) {
    throw;  // the plugin rejected its section: a config error, reported with its location
  } catch (const std::exception& e) {
    throw PluginError(PluginErrorKind::CreateFailed,
                      std::string("create() threw: ") + e.what() + context(kind, name, lib->path));
  } catch (...) {
    throw PluginError(PluginErrorKind::CreateFailed,
                      "create() threw a non-standard exception" + context(kind, name, lib->path));
  }
  if (!raw)
    throw PluginError(PluginErrorKind::CreateReturnedNull,
                      "create() returned null" + context(kind, name, lib->path));
  auto destroy = lib->desc->destroy;
  // The deleter holds the library: it stays loaded while any instance lives.
  return std::shared_ptr<void>(raw, [lib, destroy](void* p) { destroy(p); });
}

}  // namespace skillab
