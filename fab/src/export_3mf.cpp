#include <Model/COM/NMR_DLLInterfaces.h>

#include <memory>
#include <vector>

#include "anamorph/fab/export.h"
#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/error.h"

namespace anamorph::fab {
namespace {

// Releases a lib3mf object when it leaves scope.
struct Release {
  void operator()(NMR::PLib3MFBase* p) const {
    if (p) NMR::lib3mf_release(p);
  }
};
using Handle = std::unique_ptr<NMR::PLib3MFBase, Release>;

void Require(LIB3MFRESULT result, NMR::PLib3MFBase* object, const std::string& what) {
  if (result == LIB3MF_OK) return;
  std::string message = "lib3mf error";
  if (object) {
    DWORD code = 0;
    LPCSTR text = nullptr;
    NMR::lib3mf_getlasterror(object, &code, &text);
    if (text) message = text;
  }
  throw Error(what + ": " + message);
}

}  // namespace

void Write3mf(const std::filesystem::path& path, const mesh::TriMesh& mesh, const std::string& name) {
  const std::string where = "writing '" + path.string() + "'";
  NMR::PLib3MFModel* model = nullptr;
  Require(NMR::lib3mf_createmodel(&model), nullptr, where);
  Handle model_handle(model);
  Require(NMR::lib3mf_model_setunit(model, NMR::MODELUNIT_MILLIMETER), model, where);
  NMR::PLib3MFModelMeshObject* object = nullptr;
  Require(NMR::lib3mf_model_addmeshobject(model, &object), model, where);
  Handle object_handle(object);
  Require(NMR::lib3mf_object_setnameutf8(object, name.c_str()), object, where);
  std::vector<NMR::MODELMESHVERTEX> vertices(mesh.NumVertices());
  for (int v = 0; v < mesh.NumVertices(); ++v) {
    for (int k = 0; k < 3; ++k) vertices[v].m_fPosition[k] = static_cast<float>(mesh.V(v, k));
  }
  std::vector<NMR::MODELMESHTRIANGLE> triangles(mesh.NumFaces());
  for (int f = 0; f < mesh.NumFaces(); ++f) {
    for (int k = 0; k < 3; ++k) triangles[f].m_nIndices[k] = static_cast<DWORD>(mesh.F(f, k));
  }
  Require(NMR::lib3mf_meshobject_setgeometry(object, vertices.data(), static_cast<DWORD>(vertices.size()),
                                              triangles.data(), static_cast<DWORD>(triangles.size())),
          object, where);
  NMR::PLib3MFModelBuildItem* item = nullptr;
  Require(NMR::lib3mf_model_addbuilditem(model, object, nullptr, &item), model, where);
  Handle item_handle(item);
  NMR::PLib3MFModelWriter* writer = nullptr;
  Require(NMR::lib3mf_model_querywriter(model, "3mf", &writer), model, where);
  Handle writer_handle(writer);
  WriteAtomically(path, [&](const std::filesystem::path& temporary) {
    Require(NMR::lib3mf_writer_writetofileutf8(writer, temporary.string().c_str()), writer, where);
  });
}

mesh::TriMesh Read3mf(const std::filesystem::path& path) {
  const std::string where = "reading '" + path.string() + "'";
  if (!std::filesystem::exists(path)) throw Error("3MF file '" + path.string() + "' does not exist");
  NMR::PLib3MFModel* model = nullptr;
  Require(NMR::lib3mf_createmodel(&model), nullptr, where);
  Handle model_handle(model);
  NMR::PLib3MFModelReader* reader = nullptr;
  Require(NMR::lib3mf_model_queryreader(model, "3mf", &reader), model, where);
  Handle reader_handle(reader);
  Require(NMR::lib3mf_reader_readfromfileutf8(reader, path.string().c_str()), reader, where);
  NMR::PLib3MFModelResourceIterator* iterator = nullptr;
  Require(NMR::lib3mf_model_getmeshobjects(model, &iterator), model, where);
  Handle iterator_handle(iterator);
  mesh::TriMesh out;
  std::vector<NMR::MODELMESHVERTEX> vertices;
  std::vector<NMR::MODELMESHTRIANGLE> triangles;
  BOOL has_next = false;
  Require(NMR::lib3mf_resourceiterator_movenext(iterator, &has_next), iterator, where);
  while (has_next) {
    NMR::PLib3MFModelResource* resource = nullptr;
    Require(NMR::lib3mf_resourceiterator_getcurrent(iterator, &resource), iterator, where);
    Handle resource_handle(resource);
    DWORD nv = 0, nt = 0;
    Require(NMR::lib3mf_meshobject_getvertexcount(resource, &nv), resource, where);
    Require(NMR::lib3mf_meshobject_gettrianglecount(resource, &nt), resource, where);
    vertices.resize(nv);
    triangles.resize(nt);
    DWORD got = 0;
    if (nv > 0) Require(NMR::lib3mf_meshobject_getvertices(resource, vertices.data(), nv, &got), resource, where);
    if (nt > 0) Require(NMR::lib3mf_meshobject_gettriangleindices(resource, triangles.data(), nt, &got), resource, where);
    const int v0 = out.NumVertices(), f0 = out.NumFaces();
    out.V.conservativeResize(v0 + static_cast<int>(nv), 3);
    out.F.conservativeResize(f0 + static_cast<int>(nt), 3);
    for (DWORD v = 0; v < nv; ++v)
      for (int k = 0; k < 3; ++k) out.V(v0 + static_cast<int>(v), k) = vertices[v].m_fPosition[k];
    for (DWORD f = 0; f < nt; ++f)
      for (int k = 0; k < 3; ++k) out.F(f0 + static_cast<int>(f), k) = v0 + static_cast<int>(triangles[f].m_nIndices[k]);
    Require(NMR::lib3mf_resourceiterator_movenext(iterator, &has_next), iterator, where);
  }
  if (out.NumFaces() == 0) throw Error("3MF file '" + path.string() + "' holds no triangles");
  return out;
}

}  // namespace anamorph::fab
