<ServerManagerConfiguration>
  <ProxyGroup name="representations">
    <RepresentationProxy name="LaminaVolumeRepresentation"
                         class="vtkLaminaVolumeRepresentation"
                         processes="client|renderserver|dataserver"
                         base_proxygroup="representations"
                         base_proxyname="UniformGridVolumeRepresentation">
      <Documentation>ParaView's volume representation of image data, rendered by
      lamina's slice3d (view-aligned slices through a 3D texture) in ParaView's
      own OpenGL context.</Documentation>
      <DoubleVectorProperty name="LaminaSamplesPerVoxel" command="SetLaminaSamplesPerVoxel"
                            number_of_elements="1" default_values="0">
        <DoubleRangeDomain name="range" min="0" max="64" />
        <Documentation>Samples per voxel along the view; 0: lamina's default (2).</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="LaminaSkipEmptySpace" command="SetLaminaSkipEmptySpace"
                         number_of_elements="1" default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>Empty-space skipping and early ray termination.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="LaminaPreintegrated" command="SetLaminaPreintegrated"
                         number_of_elements="1" default_values="0">
        <BooleanDomain name="bool" />
        <Documentation>Pre-integrated classification.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="LaminaTextureBudgetMB" command="SetLaminaTextureBudgetMB"
                         number_of_elements="1" default_values="0">
        <IntRangeDomain name="range" min="0" />
        <Documentation>Texture memory lamina may hold (MB; 0: what the GL offers); a
        larger volume is paged.</Documentation>
      </IntVectorProperty>
    </RepresentationProxy>

    <Extension name="UniformGridRepresentation">
      <RepresentationType subproxy="LaminaVolumeRepresentation" text="lamina" />
      <SubProxy>
        <Proxy name="LaminaVolumeRepresentation" proxygroup="representations"
               proxyname="LaminaVolumeRepresentation" />
        <ShareProperties subproxy="VolumeRepresentation">
          <Exception name="Input" />
          <Exception name="Visibility" />
        </ShareProperties>
        <ExposedProperties>
          <PropertyGroup label="lamina">
            <Property name="LaminaSamplesPerVoxel" panel_visibility="advanced" />
            <Property name="LaminaSkipEmptySpace" panel_visibility="advanced" />
            <Property name="LaminaPreintegrated" panel_visibility="advanced" />
            <Property name="LaminaTextureBudgetMB" panel_visibility="advanced" />
          </PropertyGroup>
        </ExposedProperties>
      </SubProxy>
    </Extension>
  </ProxyGroup>
</ServerManagerConfiguration>
