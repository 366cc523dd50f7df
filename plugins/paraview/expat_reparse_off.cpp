// A preload library for ParaView's processes (scripts/paraview_python.sh
// loads it): every expat parser they create gets reparse deferral off.
//
// Rule: Debian 12's ParaView 5.11 stops its XML parser at a VTK XML file's
// <AppendedData> element by watching the start-element callback between the
// chunks it feeds the parser. expat 2.6.0 (and Debian 12's 2.5.0 from its
// security update deb12u2 on) defers reparsing a growing token, so the
// callback comes late, the raw bytes after the element reach the parser, and
// every .vti with raw appended data fails with "not well-formed (invalid
// token)" and an empty image (VTK issue 19258). VTK 9.3 turns the deferral
// off for its own parsers; this does the same for ParaView 5.11's, and does
// nothing where expat has no deferral.
#include <dlfcn.h>

extern "C" {
struct XML_ParserStruct;
struct XML_Memory_Handling_Suite;
}

using XML_Parser = XML_ParserStruct*;
using XML_Char = char;
using XML_Bool = unsigned char;

namespace {

// expat's own definition of `name`. Through a handle on libexpat itself, not
// RTLD_NEXT: a library that was opened with RTLD_LOCAL (Mesa's driver, for
// one) is not in the global scope RTLD_NEXT searches, yet its calls come here.
template <typename Function>
Function expat_function(const char* name) {
  static void* const expat = dlopen("libexpat.so.1", RTLD_NOW | RTLD_LOCAL);
  return expat ? reinterpret_cast<Function>(dlsym(expat, name)) : nullptr;
}

XML_Parser without_deferral(XML_Parser parser) {
  using SetDeferral = XML_Bool (*)(XML_Parser, XML_Bool);
  static const SetDeferral set_deferral = expat_function<SetDeferral>("XML_SetReparseDeferralEnabled");
  if (parser && set_deferral) set_deferral(parser, 0);
  return parser;
}

}  // namespace

extern "C" {

XML_Parser XML_ParserCreate(const XML_Char* encoding) {
  using Create = XML_Parser (*)(const XML_Char*);
  static const Create create = expat_function<Create>("XML_ParserCreate");
  return create ? without_deferral(create(encoding)) : nullptr;
}

XML_Parser XML_ParserCreateNS(const XML_Char* encoding, XML_Char separator) {
  using Create = XML_Parser (*)(const XML_Char*, XML_Char);
  static const Create create = expat_function<Create>("XML_ParserCreateNS");
  return create ? without_deferral(create(encoding, separator)) : nullptr;
}

XML_Parser XML_ParserCreate_MM(const XML_Char* encoding, const XML_Memory_Handling_Suite* memory,
                               const XML_Char* separator) {
  using Create = XML_Parser (*)(const XML_Char*, const XML_Memory_Handling_Suite*, const XML_Char*);
  static const Create create = expat_function<Create>("XML_ParserCreate_MM");
  return create ? without_deferral(create(encoding, memory, separator)) : nullptr;
}

}  // extern "C"
