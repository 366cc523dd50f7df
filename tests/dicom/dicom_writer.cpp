#include "dicom/dicom_writer.h"

#include <gdcmDataSet.h>
#include <gdcmFile.h>
#include <gdcmImageChangeTransferSyntax.h>
#include <gdcmImageReader.h>
#include <gdcmImageWriter.h>
#include <gdcmSequenceOfItems.h>
#include <gdcmTransferSyntax.h>
#include <gdcmWriter.h>

#include <cstdio>
#include <stdexcept>

namespace lamina::test {

namespace {

std::string ds_text(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.10g", value);  // DS holds at most 16 characters
  return text;
}

std::string ds_list(const double* values, int count) {
  std::string text;
  for (int i = 0; i < count; ++i) text += (i ? "\\" : "") + ds_text(values[i]);
  return text;
}

void put(gdcm::DataSet& ds, uint16_t group, uint16_t element, gdcm::VR vr, std::string value) {
  if (value.size() % 2) value += vr == gdcm::VR::UI ? '\0' : ' ';
  gdcm::DataElement de(gdcm::Tag(group, element));
  de.SetVR(vr);
  de.SetByteValue(value.data(), gdcm::VL(uint32_t(value.size())));
  ds.Replace(de);
}

void put_us(gdcm::DataSet& ds, uint16_t group, uint16_t element, uint16_t value) {
  gdcm::DataElement de(gdcm::Tag(group, element));
  de.SetVR(gdcm::VR::US);
  de.SetByteValue(reinterpret_cast<const char*>(&value), gdcm::VL(2));
  ds.Replace(de);
}

void put_sequence(gdcm::DataSet& ds, uint16_t group, uint16_t element, const std::vector<gdcm::DataSet>& items) {
  gdcm::SmartPointer<gdcm::SequenceOfItems> sq = new gdcm::SequenceOfItems;
  sq->SetLengthToUndefined();
  for (const gdcm::DataSet& nested : items) {
    gdcm::Item item;
    item.SetVLToUndefined();
    item.SetNestedDataSet(nested);
    sq->AddItem(item);
  }
  gdcm::DataElement de(gdcm::Tag(group, element));
  de.SetVR(gdcm::VR::SQ);
  de.SetValue(*sq);
  de.SetVLToUndefined();
  ds.Replace(de);
}

std::vector<int16_t> pattern_pixels(const DicomSliceSpec& spec) {
  std::vector<int16_t> pixels(size_t(spec.columns) * spec.rows);
  for (size_t n = 0; n < pixels.size(); ++n) pixels[n] = int16_t(int(n) * 37 - 500 + spec.instance * 11);
  return pixels;
}

// The attributes every test file shares: identity, series, image pixel module.
gdcm::DataSet base_dataset(const DicomSliceSpec& spec, const char* sop_class, int frames) {
  gdcm::DataSet ds;
  put(ds, 0x0008, 0x0016, gdcm::VR::UI, sop_class);
  put(ds, 0x0008, 0x0018, gdcm::VR::UI, spec.series_uid + "." + std::to_string(spec.instance));
  put(ds, 0x0008, 0x0060, gdcm::VR::CS, "CT");
  put(ds, 0x0008, 0x103e, gdcm::VR::LO, spec.series_description);
  put(ds, 0x0020, 0x000d, gdcm::VR::UI, "1.2.826.0.1.3680043.2.1125.9");
  put(ds, 0x0020, 0x000e, gdcm::VR::UI, spec.series_uid);
  put(ds, 0x0020, 0x0011, gdcm::VR::IS, spec.series_number);
  put(ds, 0x0020, 0x0013, gdcm::VR::IS, std::to_string(spec.instance));
  if (!spec.image) return ds;
  put_us(ds, 0x0028, 0x0002, 1);
  put(ds, 0x0028, 0x0004, gdcm::VR::CS, "MONOCHROME2");
  if (frames > 0) put(ds, 0x0028, 0x0008, gdcm::VR::IS, std::to_string(frames));
  put_us(ds, 0x0028, 0x0010, uint16_t(spec.rows));
  put_us(ds, 0x0028, 0x0011, uint16_t(spec.columns));
  put_us(ds, 0x0028, 0x0100, 16);
  put_us(ds, 0x0028, 0x0101, 16);
  put_us(ds, 0x0028, 0x0102, 15);
  put_us(ds, 0x0028, 0x0103, 1);
  return ds;
}

void put_pixels(gdcm::DataSet& ds, const std::vector<int16_t>& pixels) {
  gdcm::DataElement de(gdcm::Tag(0x7fe0, 0x0010));
  de.SetVR(gdcm::VR::OW);
  de.SetByteValue(reinterpret_cast<const char*>(pixels.data()), gdcm::VL(uint32_t(pixels.size() * 2)));
  ds.Replace(de);
}

void write_file(const std::string& path, const gdcm::DataSet& ds, const std::string& transfer_syntax_uid) {
  gdcm::Writer writer;
  writer.SetFileName(path.c_str());
  writer.GetFile().SetDataSet(ds);
  gdcm::FileMetaInformation& meta = writer.GetFile().GetHeader();
  meta.SetDataSetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
  if (!transfer_syntax_uid.empty()) {
    // The meta header names the syntax; the data set stays explicit little endian (what a
    // file from a newer codec looks like to a reader that does not know it).
    gdcm::DataElement de(gdcm::Tag(0x0002, 0x0010));
    std::string uid = transfer_syntax_uid;
    if (uid.size() % 2) uid += '\0';
    de.SetVR(gdcm::VR::UI);
    de.SetByteValue(uid.data(), gdcm::VL(uint32_t(uid.size())));
    meta.Replace(de);
    writer.CheckFileMetaInformationOff();
  }
  if (!writer.Write()) throw std::runtime_error("GDCM could not write " + path);
}

}  // namespace

void write_dicom_slice(const std::string& path, const DicomSliceSpec& spec) {
  gdcm::DataSet ds = base_dataset(spec, "1.2.840.10008.5.1.4.1.1.2", 0);  // CT Image Storage
  if (spec.image) {
    put(ds, 0x0020, 0x0032, gdcm::VR::DS, ds_list(&spec.position.x, 3));
    put(ds, 0x0020, 0x0037, gdcm::VR::DS, ds_list(spec.orientation.data(), 6));
    put(ds, 0x0028, 0x0030, gdcm::VR::DS, ds_list(&spec.pixel_spacing.x, 2));
    put(ds, 0x0018, 0x0050, gdcm::VR::DS, "2");
    put(ds, 0x0028, 0x1052, gdcm::VR::DS, ds_text(spec.intercept));
    put(ds, 0x0028, 0x1053, gdcm::VR::DS, ds_text(spec.slope));
    put_pixels(ds, spec.pixels.empty() ? pattern_pixels(spec) : spec.pixels);
  }
  write_file(path, ds, spec.transfer_syntax_uid);
}

void write_dicom_enhanced(const std::string& path, const DicomSliceSpec& spec, const std::vector<glm::dvec3>& positions,
                          const std::vector<int16_t>& frames_pixels) {
  gdcm::DataSet ds = base_dataset(spec, "1.2.840.10008.5.1.4.1.1.2.1", int(positions.size()));  // Enhanced CT
  gdcm::DataSet orientation, measures, value, shared;
  put(orientation, 0x0020, 0x0037, gdcm::VR::DS, ds_list(spec.orientation.data(), 6));
  put(measures, 0x0028, 0x0030, gdcm::VR::DS, ds_list(&spec.pixel_spacing.x, 2));
  put(measures, 0x0018, 0x0050, gdcm::VR::DS, "2");
  put(value, 0x0028, 0x1052, gdcm::VR::DS, ds_text(spec.intercept));
  put(value, 0x0028, 0x1053, gdcm::VR::DS, ds_text(spec.slope));
  put(value, 0x0028, 0x1054, gdcm::VR::LO, "HU");
  put_sequence(shared, 0x0020, 0x9116, {orientation});
  put_sequence(shared, 0x0028, 0x9110, {measures});
  put_sequence(shared, 0x0028, 0x9145, {value});
  std::vector<gdcm::DataSet> frames;
  for (const glm::dvec3& p : positions) {
    gdcm::DataSet plane, frame;
    put(plane, 0x0020, 0x0032, gdcm::VR::DS, ds_list(&p.x, 3));
    put_sequence(frame, 0x0020, 0x9113, {plane});
    frames.push_back(frame);
  }
  put_sequence(ds, 0x5200, 0x9229, {shared});
  put_sequence(ds, 0x5200, 0x9230, frames);
  put_pixels(ds, frames_pixels);
  write_file(path, ds, "");
}

void transcode_dicom(const std::string& in, const std::string& out, const std::string& transfer_syntax_uid) {
  gdcm::ImageReader reader;
  reader.SetFileName(in.c_str());
  if (!reader.Read()) throw std::runtime_error("GDCM could not read " + in);
  gdcm::ImageChangeTransferSyntax change;
  change.SetTransferSyntax(gdcm::TransferSyntax(gdcm::TransferSyntax::GetTSType(transfer_syntax_uid.c_str())));
  change.SetInput(reader.GetImage());
  if (!change.Change()) throw std::runtime_error("GDCM could not transcode " + in + " to " + transfer_syntax_uid);
  gdcm::ImageWriter writer;
  writer.SetFileName(out.c_str());
  writer.SetFile(reader.GetFile());
  writer.SetImage(change.GetOutput());
  if (!writer.Write()) throw std::runtime_error("GDCM could not write " + out);
}

}  // namespace lamina::test
